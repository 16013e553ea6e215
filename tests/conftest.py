"""Shared test helpers: the project root and a builder for small hand-made mazes."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Callable

import pytest

#: The repository root (the folder holding main.py); tests run subprocesses from here.
ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from sim.maze import Maze  # noqa: E402  (needs ROOT on sys.path)


def maze_from_rows(
    rows: list[str] | str,
    *,
    motion: str | None = None,
    obstacles: list[dict] | None = None,
    name: str = "test",
    seed: int | None = None,
) -> Maze:
    """A validated maze from text rows (``.#SGO``).

    ``motion`` sets the motion model of every ``O`` (default ``random_walk``); ``obstacles``
    is the YAML ``dynamic_obstacles`` list for per-obstacle overrides (wins over ``motion``).
    """
    if isinstance(rows, str):
        rows = [line.strip() for line in rows.strip().splitlines()]
    data: dict = {"format": "ddqna-maze/1", "name": name, "grid": list(rows)}
    if seed is not None:
        data["seed"] = seed
    overrides = {tuple(o["cell"]): dict(o) for o in obstacles or []}
    if motion is not None:
        for r, row in enumerate(rows):
            for c, ch in enumerate(row):
                if ch == "O":
                    overrides.setdefault((r, c), {"cell": [r, c], "motion": motion})
    if overrides:
        data["dynamic_obstacles"] = list(overrides.values())
    return Maze.from_dict(data, source="<test>", default_name=name)


@pytest.fixture(scope="session")
def root() -> Path:
    """The repository root."""
    return ROOT


@pytest.fixture(scope="session")
def make_maze() -> Callable[..., Maze]:
    """``make_maze(rows, motion=..., obstacles=...)``: see ``maze_from_rows``."""
    return maze_from_rows
