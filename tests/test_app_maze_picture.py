"""The maze picture of ``screenshot`` (and so of the headless demo's ``plots/maze.png``) draws
what every view draws: each obstacle with its motion's letter (R for a random walk)."""

from __future__ import annotations

import argparse
import os

from conftest import maze_from_rows


def letter_pixels(image, cell, px, ink=(40, 34, 0)) -> int:
    """Pixels of the letter's dark ink inside ``cell`` (the obstacle's square is yellow)."""
    x0, y0 = cell[1] * px, cell[0] * px
    return sum(
        1
        for x in range(x0 + px // 4, x0 + 3 * px // 4)
        for y in range(y0 + px // 4, y0 + 3 * px // 4)
        if sum(abs(a - b) for a, b in zip(tuple(image.get_at((x, y)))[:3], ink)) < 25
    )


def test_the_picture_draws_the_obstacles_letter(tmp_path):
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
    import pygame

    from app.commands import screenshot
    from app.ui import maze_view as render

    maze = maze_from_rows(["S....", ".....", "..O..", "....G"], motion="random_walk", name="one-r")
    assert render.MOTION_LETTERS["random_walk"] == "R"
    path = tmp_path / "maze.yaml"
    maze.save(path)
    out = tmp_path / "maze.png"
    assert screenshot.run(argparse.Namespace(maze=str(path), run=None, out=str(out), cell=48)) == 0
    image = pygame.image.load(str(out))
    assert tuple(image.get_at((2 * 48 + 6, 2 * 48 + 12)))[:3] == render.OBSTACLE  # the square...
    assert letter_pixels(image, (2, 2), 48) > 20  # ...and its letter on it
    assert letter_pixels(image, (1, 1), 48) == 0  # a free cell has none
