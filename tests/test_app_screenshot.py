"""The ``screenshot`` command, the bare app's fallback without a display, the GUI benchmark, the layers."""

from __future__ import annotations

import os
import subprocess
import sys
import types
from pathlib import Path

import pytest
from inprocess import run_main

ROOT = Path(__file__).resolve().parent.parent
MAZE = ROOT / "saves" / "mazes" / "paper" / "env-11-k3.yaml"


def pixel(image, cell, px):
    """The colour a quarter of the way into ``cell`` (clear of the S / G letter and of the grid line)."""
    return tuple(image.get_at((cell[1] * px + px // 4, cell[0] * px + px // 4)))[:3]


def test_screenshot_size_and_colours(tmp_path):
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
    import pygame

    from app.ui import maze_view as render
    from sim.maze import Maze

    out = tmp_path / "shot.png"
    result = run_main("--no-display", "screenshot", str(MAZE), "--out", str(out), "--cell", "20")
    assert result.returncode == 0, result.stderr
    maze = Maze.load(MAZE)
    image = pygame.image.load(str(out))
    assert image.get_size() == (maze.cols * 20, maze.rows * 20)
    wall = tuple(int(v) for v in next(iter(zip(*maze.walls.nonzero()))))
    assert pixel(image, maze.start, 20) == render.START
    assert pixel(image, maze.goal, 20) == render.GOAL
    assert pixel(image, wall, 20) == render.WALL
    assert pixel(image, maze.obstacles[0].cell, 20) == render.OBSTACLE
    free = next(
        (r, c)
        for r in range(maze.rows)
        for c in range(maze.cols)
        if not maze.walls[r, c]
        and (r, c) not in (maze.start, maze.goal)
        and (r, c) not in [o.cell for o in maze.obstacles]
    )
    assert pixel(image, free, 20) == render.FREE
    # the paper's colour scheme, as the issue asks: blue walls, green start, red goal, yellow obstacles
    r, g, b = render.WALL
    assert b > 200 and b > r + 100
    assert render.START[1] > 180 > render.START[0] and render.GOAL[0] > 200 > render.GOAL[1] + 100
    assert render.OBSTACLE[0] > 200 and render.OBSTACLE[1] > 180 and render.OBSTACLE[2] < 60


def test_screenshot_with_a_run_and_bad_input(tmp_path):
    import torch

    from agents.learning.config import AgentConfig
    from agents.learning.trainer import Trainer
    from agents.runs.folder import write_run
    from sim.maze import Maze

    torch.set_num_threads(1)
    maze = Maze.load(MAZE)
    trainer = Trainer.single(maze, AgentConfig.for_algo("ddqna", episodes=3, max_steps=50), 0)
    while not trainer.finished:
        trainer.step()
    run_dir = tmp_path / "run"
    write_run(
        run_dir,
        maze=maze,
        config=trainer.config,
        seed=0,
        weights=trainer.weights(0),
        history=trainer.runs[0].history,
        train_stats={"env_steps": 1, "updates": 1, "wall_seconds": 1.0, "steps_per_second": 1.0},
        plot=False,
    )
    out = tmp_path / "run.png"
    result = run_main(
        "--no-display", "screenshot", str(MAZE), "--run", str(run_dir), "--out", str(out), "--cell", "16"
    )
    assert result.returncode == 0, result.stderr
    import pygame

    assert pygame.image.load(str(out)).get_size() == (maze.cols * 16, maze.rows * 16)
    for args, words in (
        (["--out", str(tmp_path / "x.jpg")], "PNG"),
        (["--out", str(out), "--cell", "1"], "--cell"),
        (["--out", str(out), "--run", str(tmp_path)], "run.yaml"),
    ):
        result = run_main("--no-display", "screenshot", str(MAZE), *args)
        assert (
            result.returncode == 2 and words in result.stderr and len(result.stderr.strip().splitlines()) == 1
        )
    result = run_main("--no-display", "screenshot", str(tmp_path / "missing.yaml"), "--out", str(out))
    assert result.returncode == 2 and "no such file" in result.stderr


def test_no_display_falls_back_to_the_demo(monkeypatch, capsys):
    from app.commands import gui

    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.delenv("SDL_VIDEODRIVER", raising=False)
    if sys.platform.startswith("linux"):
        assert gui.display_available() is False
    calls = []
    fake = types.ModuleType("app.commands.demo")
    fake.run = lambda args: calls.append(args) or 0
    monkeypatch.setitem(sys.modules, "app.commands.demo", fake)
    monkeypatch.setattr(gui, "display_available", lambda: False)
    args = types.SimpleNamespace(no_display=False, ui_scale=None, command=None)
    assert gui.run(args) == 0 and calls == [args]
    assert "no display" in capsys.readouterr().err


def test_layers_app_commands_does_not_import_pygame():
    code = "import sys, app.commands, sim.env, agents.learning.trainer, agents.runs.folder; assert 'pygame' not in sys.modules, 'pygame imported'"
    result = subprocess.run(
        [sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=120
    )
    assert result.returncode == 0, result.stderr


@pytest.mark.slow
def test_bench_gui_reports_its_figures():
    from app.bench_gui import bench_gui

    figures = bench_gui(frames=10, max_speed_seconds=0.3, warmup=20)  # quick: its shape, not its figures
    max_speed = figures.pop("max_speed")
    assert set(figures) == {
        "frame_ms_p50",
        "frame_ms_p95",
        "train_steps_per_second",
        "headless_steps_per_second",
    }
    assert all(v > 0 for v in figures.values())
    # the app at max speed against the headless loop on the same maze, settings and start
    assert max_speed["maze"].endswith("comb.yaml") and max_speed["ratio"] > 0
    assert max_speed["app_steps_per_second"] > 0 and max_speed["headless_steps_per_second"] > 0
    assert 0 < max_speed["frames_per_second"] <= 61
    assert max_speed["same_episodes"] is True  # the headless loop timed the steps the app took
