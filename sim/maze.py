"""The maze model and its YAML file format (docs/usage.md, "Files").

A file looks like::

    format: ddqna-maze/1
    name: env-01
    seed: 17
    grid:
      - "S..#......"
      - "...O......"
      ...
    dynamic_obstacles:          # optional: override the motion of an ``O``
      - cell: [1, 3]
        motion: patrol          # random_walk (default) or another of sim.motions.MOTIONS
        waypoints: [[1, 3], [1, 8]]

Every problem with a file raises ``MazeError`` whose message names the file, the line or
field, and what to change.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from infra.fileio import atomic_write_text
from infra.yamlsafe import YamlFileError, parse_yaml, read_yaml_text, yaml_problem
from sim.constants import MAX_MAZE_FILE_BYTES, Cell
from sim.maze_schema import FORMAT, GRID_CHARS, MazeError, check_maze, parse_maze
from sim.motions import MOTIONS

__all__ = ["FORMAT", "GRID_CHARS", "MOTIONS", "DynamicObstacle", "Maze", "MazeError"]


@dataclass(frozen=True)
class DynamicObstacle:
    """A moving obstacle: its start cell and how it moves each step."""

    cell: Cell
    motion: str = "random_walk"
    waypoints: tuple[Cell, ...] = ()

    def __post_init__(self) -> None:
        # Plain int tuples whatever was passed (lists, numpy ints), so equality and hashing hold.
        object.__setattr__(self, "cell", (int(self.cell[0]), int(self.cell[1])))
        object.__setattr__(self, "waypoints", tuple((int(w[0]), int(w[1])) for w in self.waypoints))


@dataclass(eq=False)
class Maze:
    """A grid maze: static walls, start, goal and dynamic obstacles (sorted row-major)."""

    walls: np.ndarray
    start: Cell
    goal: Cell
    obstacles: list[DynamicObstacle] = field(default_factory=list)
    name: str = "maze"
    seed: int | None = None

    def __post_init__(self) -> None:
        self.walls = np.array(self.walls, dtype=bool)
        self.start = (int(self.start[0]), int(self.start[1]))
        self.goal = (int(self.goal[0]), int(self.goal[1]))
        self.obstacles = sorted(self.obstacles, key=lambda o: o.cell)

    @property
    def rows(self) -> int:
        """Number of grid rows."""
        return int(self.walls.shape[0])

    @property
    def cols(self) -> int:
        """Number of grid columns."""
        return int(self.walls.shape[1])

    @property
    def shape(self) -> tuple[int, int]:
        """``(rows, cols)``."""
        return self.rows, self.cols

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Maze):
            return NotImplemented
        return (
            np.array_equal(self.walls, other.walls)
            and self.start == other.start
            and self.goal == other.goal
            and self.obstacles == other.obstacles
            and self.name == other.name
            and self.seed == other.seed
        )

    def grid_rows(self) -> list[str]:
        """The grid as text rows of ``.#SGO``."""
        chars = np.where(self.walls, "#", ".").astype("<U1")
        for obstacle in self.obstacles:
            chars[obstacle.cell] = "O"
        chars[self.start] = "S"
        chars[self.goal] = "G"
        return ["".join(row) for row in chars]

    def validate(self, source: str = "<maze>") -> None:
        """Raise ``MazeError`` if this maze cannot be used (size, overlap, unreachable goal...)."""
        check_maze(self, source)

    def to_dict(self) -> dict[str, Any]:
        """The plain-data form written to YAML (also embedded in ``run.yaml``)."""
        data: dict[str, Any] = {"format": FORMAT, "name": self.name}
        if self.seed is not None:
            data["seed"] = int(self.seed)
        data["grid"] = self.grid_rows()
        overrides = [
            {
                "cell": list(o.cell),
                "motion": o.motion,
                **({"waypoints": [list(w) for w in o.waypoints]} if o.waypoints else {}),
            }
            for o in self.obstacles
            if o.motion != "random_walk" or o.waypoints
        ]
        if overrides:
            data["dynamic_obstacles"] = overrides
        return data

    def to_text(self) -> str:
        """The maze as a YAML document."""
        data = self.to_dict()
        grid = data.pop("grid")
        overrides = data.pop("dynamic_obstacles", None)
        text = yaml.safe_dump(data, sort_keys=False)
        # One quoted row per line, so the file reads like the maze and errors can name a line.
        text += "grid:\n" + "".join(f'  - "{row}"\n' for row in grid)
        if overrides:
            text += yaml.safe_dump({"dynamic_obstacles": overrides}, sort_keys=False, default_flow_style=None)
        return text

    def save(self, path: str | os.PathLike) -> None:
        """Write the maze to ``path`` atomically."""
        atomic_write_text(path, self.to_text())

    @classmethod
    def from_dict(cls, data: Any, source: str = "<maze>", default_name: str = "maze") -> "Maze":
        """Build and validate a maze from parsed YAML data."""
        return cls._from_data(data, source, default_name, grid_lines=None)

    @classmethod
    def from_text(cls, text: str, source: str = "<text>", default_name: str = "maze") -> "Maze":
        """Parse and validate a YAML maze document."""
        text = text.lstrip("\ufeff").replace("\r\n", "\n").replace("\r", "\n")
        if not text.strip():
            raise MazeError(
                f"{source}: the file is empty; a maze file needs at least `format: {FORMAT}` and a `grid:`"
            )
        try:
            node = yaml.compose(text, Loader=yaml.SafeLoader)  # for the grid rows' line numbers
            data = parse_yaml(text, source)  # refuses alias bombs, keys given twice, unbuildable scalars
        except (yaml.YAMLError, RecursionError) as exc:
            raise MazeError(yaml_problem(source, exc, text)) from None
        except YamlFileError as exc:
            raise MazeError(str(exc)) from None
        return cls._from_data(data, source, default_name, grid_lines=_grid_line_numbers(node))

    @classmethod
    def _from_data(cls, data: Any, source: str, default_name: str, grid_lines: list[int] | None) -> "Maze":
        """The checked maze of a file's parsed YAML (``sim.maze_schema``)."""
        parts = parse_maze(data, source, default_name, grid_lines)
        names = parts.pop("names")
        maze = cls(**{**parts, "obstacles": [DynamicObstacle(*o) for o in parts["obstacles"]]})
        check_maze(maze, source, names)
        return maze

    @classmethod
    def load(cls, path: str | os.PathLike) -> "Maze":
        """Read a maze file; every problem raises ``MazeError`` naming the file."""
        path = Path(path)
        try:
            text, _raw = read_yaml_text(path, MAX_MAZE_FILE_BYTES, "a maze file")
        except YamlFileError as exc:
            raise MazeError(str(exc)) from None
        return cls.from_text(text, source=str(path), default_name=path.stem)


def _grid_line_numbers(node: Any) -> list[int] | None:
    """1-based file line of each grid row, when the grid is a YAML list or block string."""
    if not isinstance(node, yaml.MappingNode):
        return None
    for key, value in node.value:
        if isinstance(key, yaml.ScalarNode) and key.value == "grid":
            if isinstance(value, yaml.SequenceNode):
                return [item.start_mark.line + 1 for item in value.value]
            if isinstance(value, yaml.ScalarNode):
                first = value.start_mark.line + (2 if value.style in ("|", ">") else 1)
                return [first + i for i in range(len(str(value.value).splitlines()))]
    return None
