"""``screenshot MAZE [--run DIR] --out F.png [--cell PX]``: the maze view alone, rendered headless.

The image is exactly ``cols * PX`` by ``rows * PX`` pixels. With ``--run`` the run's first
test episode is drawn (from ``test_episodes.json`` when it was recorded on this maze,
otherwise one greedy test episode is run) against the static shortest path, as the paper's
Figures 5-6.
"""

from __future__ import annotations

import argparse
import io
import os
from pathlib import Path
from typing import TYPE_CHECKING

from app.commands import UserError
from app.commands.args import path_arg
from infra.fileio import atomic_write_bytes
from infra.names import printable

if TYPE_CHECKING:
    from sim.maze import Maze

#: What ``main.py --help`` says the command does.
HELP = "render the maze view headless to a PNG"


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The ``screenshot`` command's arguments."""
    p.add_argument("maze", help="the maze file to draw")
    p.add_argument("--run", default=None, help="draw this run's test path")
    p.add_argument("--out", type=path_arg, required=True, help="the PNG to write (atomically)")
    p.add_argument("--cell", type=int, default=48, help="pixels per cell")


MAX_IMAGE_SIDE = 16384


def run_path(run_dir: str, maze: Maze) -> list[tuple[int, int]]:
    """The agent's path in the run's first test episode on ``maze``."""
    # torch with the run's network: only with --run
    from agents.runs.evaluate import evaluate, read_test_episodes
    from agents.runs.folder import load_run

    run = load_run(run_dir)
    if run.maze == maze or (
        run.maze.grid_rows() == maze.grid_rows() and run.maze.obstacles == maze.obstacles
    ):
        try:
            episodes = read_test_episodes(run_dir)
            if episodes and episodes[0].get("path"):
                return [tuple(cell) for cell in episodes[0]["path"]]
        except (OSError, ValueError):
            pass  # no recorded test episodes: run one below
    policy = run.policy(maze)
    cfg = run.config
    result = evaluate(
        policy, maze, episodes=1, seed=run.seed, algo=run.algo, reward=cfg.reward, **cfg.env_options()
    )
    return [tuple(cell) for cell in result.episodes[0]["path"]]


def run(args) -> int:
    """Render the maze (and a run's test path) to ``args.out``."""
    if args.cell < 2 or args.cell > 512:
        raise UserError(f"--cell {args.cell}: use between 2 and 512 pixels per cell")
    out = Path(args.out)
    if out.suffix.lower() != ".png":
        raise UserError(f"--out {args.out}: the screenshot is a PNG; give a file name ending in .png")
    from sim.maze import Maze  # numpy and yaml: not loaded while the command line is parsed

    maze = Maze.load(args.maze)
    if max(maze.rows, maze.cols) * args.cell > MAX_IMAGE_SIDE:
        raise UserError(
            f"--cell {args.cell}: the image would be larger than {MAX_IMAGE_SIDE} pixels; use a smaller --cell"
        )
    path = shortest = None
    if args.run:
        from sim.astar import shortest_path  # numpy: as the maze

        path = run_path(args.run, maze)
        shortest = shortest_path(maze.walls, maze.start, maze.goal)
    os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
    os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
    import pygame

    from app.ui.maze_view import render_maze_image  # pygame: after the SDL settings above

    surface = render_maze_image(maze, args.cell, path=path, shortest=shortest)
    # Encoded in memory first: pygame writing a file on a full disk reports success and
    # leaves it truncated. Written as bytes, a short write is an OSError naming the file.
    buffer = io.BytesIO()
    try:
        pygame.image.save(surface, buffer, "png")
    except pygame.error as exc:
        raise UserError(f"--out {args.out}: cannot encode the image ({exc})") from None
    try:
        atomic_write_bytes(out, buffer.getvalue())
    except OSError as exc:
        raise UserError(
            f"{exc.filename or out}: cannot write the image ({exc.strerror or exc}); the old file, if any, is unchanged"
        ) from None
    print(f"wrote {printable(str(out))} ({surface.get_width()}x{surface.get_height()})")
    return 0
