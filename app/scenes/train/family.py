"""Maze families for the train scene: parse a spec or a folder, within the app's size limit."""

from __future__ import annotations

from pathlib import Path

from sim.maze import Maze, MazeError

#: The family spec the settings start with.
DEFAULT_FAMILY = "random:10x10:count=200:seed=0"
#: Most mazes the app generates or loads for a family (they are built before training starts;
#: the ``train --mazes`` command takes up to ``sim.families.MAX_FAMILY_SIZE``).
MAX_APP_FAMILY = 5000


def load_family(spec: str) -> tuple[list[Maze], str]:
    """The mazes of ``spec`` and the spec to store (a folder made absolute); ``MazeError`` when bad or too big."""
    from sim.families import parse_family

    spec = spec.strip()
    if not spec:
        raise MazeError(f"give a maze family: a folder of maze files or a spec like {DEFAULT_FAMILY}")
    if spec.startswith("random:"):
        counts = [part.partition("=")[2] for part in spec.split(":")[2:] if part.startswith("count=")]
        if counts and counts[-1].isdigit() and int(counts[-1]) > MAX_APP_FAMILY:
            raise MazeError(
                f"{spec}: the app trains on at most {MAX_APP_FAMILY} mazes; use the train command with --mazes for more"
            )
    else:
        folder = Path(spec).expanduser()
        if folder.is_dir():
            if sum(1 for _ in zip(range(MAX_APP_FAMILY + 1), folder.glob("*.yaml"))) > MAX_APP_FAMILY:
                raise MazeError(
                    f"{spec}: the app trains on at most {MAX_APP_FAMILY} mazes; use the train command with --mazes for more"
                )
            spec = str(folder.resolve())
    return parse_family(spec), spec
