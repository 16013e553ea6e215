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
from sim.astar import astar
from sim.constants import MAX_MAZE_FILE_BYTES, MAX_SIZE, MIN_SIZE, Cell
from sim.motions import MAX_WAYPOINTS, MOTIONS

FORMAT = "ddqna-maze/1"
GRID_CHARS = {".": "free", "#": "wall", "S": "start", "G": "goal", "O": "dynamic obstacle"}
TOP_LEVEL_KEYS = ("format", "name", "seed", "grid", "dynamic_obstacles")
OBSTACLE_KEYS = ("cell", "motion", "waypoints")


class MazeError(ValueError):
    """An invalid maze or maze file; the message names where and how to fix it."""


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
        _validate_maze(self, source)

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
        return _maze_from_data(data, source, default_name, grid_lines=None)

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
        return _maze_from_data(data, source, default_name, grid_lines=_grid_line_numbers(node))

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


def _parse_cell(value: Any, rows: int, cols: int, where: str) -> Cell:
    if (
        not isinstance(value, (list, tuple))
        or len(value) != 2
        or not all(isinstance(v, int) and not isinstance(v, bool) for v in value)
    ):
        raise MazeError(f"{where}: must be a cell [row, col] of two integers, got {value!r}")
    r, c = value
    if not (0 <= r < rows and 0 <= c < cols):
        raise MazeError(f"{where}: cell [{r}, {c}] is outside the {rows}x{cols} grid")
    return (r, c)


def _maze_from_data(data: Any, source: str, default_name: str, grid_lines: list[int] | None) -> Maze:  # noqa: C901 (one pass over the maze file's fields; the schema reader is to replace it)
    if data is None:
        raise MazeError(f"{source}: the file is empty; a maze file needs `format: {FORMAT}` and a `grid:`")
    if not isinstance(data, dict):
        raise MazeError(
            f"{source}: the top level must be a mapping with `format:` and `grid:`, not a {type(data).__name__}"
        )
    unknown = [k for k in data if k not in TOP_LEVEL_KEYS]
    if unknown:
        raise MazeError(f"{source}: unknown key {unknown[0]!r}; allowed keys are {', '.join(TOP_LEVEL_KEYS)}")
    if "format" not in data:
        raise MazeError(f"{source}: field 'format' is missing; add `format: {FORMAT}` as the first line")
    if data["format"] != FORMAT:
        raise MazeError(f"{source}: field 'format' is {data['format']!r}; this program reads {FORMAT!r}")
    name = data.get("name", default_name)
    if not isinstance(name, (str, int)) or isinstance(name, bool):
        raise MazeError(f"{source}: field 'name' must be text, got {name!r}")
    seed = data.get("seed")
    if seed is not None and (not isinstance(seed, int) or isinstance(seed, bool)):
        raise MazeError(f"{source}: field 'seed' must be an integer, got {seed!r}")

    grid = data.get("grid")
    if grid is None:
        raise MazeError(f"{source}: field 'grid' is missing; give the maze as rows of . # S G O")
    if isinstance(grid, str):
        grid = grid.splitlines()

    def line_of(i: int) -> str:
        if grid_lines is not None and i < len(grid_lines):
            return f"line {grid_lines[i]} (grid row {i})"
        return f"grid row {i}"

    if not isinstance(grid, list):
        raise MazeError(f"{source}: field 'grid' must be a list of text rows like \"S..#\"")
    for r, row in enumerate(grid):
        if not isinstance(row, str):
            raise MazeError(f'{source}: {line_of(r)}: must be a quoted text row like "S..#", got {row!r}')
    grid = [row.strip() for row in grid]

    rows = len(grid)
    cols = len(grid[0]) if grid else 0
    size_error = f"{source}: field 'grid': the grid is {rows}x{cols}; rows and cols must each be between {MIN_SIZE} and {MAX_SIZE}"
    if not MIN_SIZE <= rows <= MAX_SIZE:
        raise MazeError(size_error)
    for r, row in enumerate(grid):
        if len(row) != cols:
            raise MazeError(
                f"{source}: {line_of(r)}: has {len(row)} cells but row 0 has {cols}; every row must be the same length"
            )
    if not MIN_SIZE <= cols <= MAX_SIZE:
        raise MazeError(size_error)
    walls = np.zeros((rows, cols), dtype=bool)
    starts, goals, obstacle_cells = [], [], []
    for r, row in enumerate(grid):
        for c, ch in enumerate(row):
            if ch not in GRID_CHARS:
                raise MazeError(
                    f"{source}: {line_of(r)}: unknown character {ch!r} at column {c}; use . free, # wall, S start, G goal, O obstacle"
                )
            if ch == "#":
                walls[r, c] = True
            elif ch == "S":
                starts.append((r, c))
            elif ch == "G":
                goals.append((r, c))
            elif ch == "O":
                obstacle_cells.append((r, c))
    for label, found, char in (("start", starts, "S"), ("goal", goals, "G")):
        if not found:
            raise MazeError(f"{source}: field 'grid': there is no {label}; mark exactly one cell with {char}")
        if len(found) > 1:
            cells = ", ".join(f"[{r}, {c}]" for r, c in found)
            raise MazeError(
                f"{source}: field 'grid': {len(found)} {label}s at {cells}; keep exactly one {char}"
            )

    motions: dict[Cell, DynamicObstacle] = {c: DynamicObstacle(c) for c in obstacle_cells}
    overrides = data.get("dynamic_obstacles") or []
    if not isinstance(overrides, list):
        raise MazeError(f"{source}: field 'dynamic_obstacles' must be a list of {{cell, motion, waypoints}}")
    overridden: dict[Cell, int] = {}
    for i, entry in enumerate(overrides):
        where = f"{source}: dynamic_obstacles[{i}]"
        if not isinstance(entry, dict):
            raise MazeError(f"{where}: must be a mapping with cell, motion and optional waypoints")
        bad = [k for k in entry if k not in OBSTACLE_KEYS]
        if bad:
            raise MazeError(f"{where}: unknown key {bad[0]!r}; allowed keys are {', '.join(OBSTACLE_KEYS)}")
        if "cell" not in entry:
            raise MazeError(f"{where}: field 'cell' is missing; give the obstacle's start as [row, col]")
        cell = _parse_cell(entry["cell"], rows, cols, f"{where}.cell")
        if walls[cell]:
            raise MazeError(
                f"{where}.cell: [{cell[0]}, {cell[1]}] is a wall; an obstacle must start on an O cell"
            )
        if cell not in motions:
            raise MazeError(
                f"{where}.cell: [{cell[0]}, {cell[1]}] has no O in the grid; put an O there or fix the cell"
            )
        if cell in overridden:
            raise MazeError(
                f"{where}.cell: [{cell[0]}, {cell[1]}] is already described by dynamic_obstacles[{overridden[cell]}]; keep one entry per obstacle"
            )
        overridden[cell] = i
        motion = entry.get("motion", "random_walk")
        if motion not in MOTIONS:
            raise MazeError(f"{where}.motion: unknown motion {motion!r}; use one of {', '.join(MOTIONS)}")
        raw_waypoints = entry.get("waypoints") or []
        if not isinstance(raw_waypoints, list):
            raise MazeError(f"{where}.waypoints: must be a list of [row, col] cells")
        if len(raw_waypoints) > MAX_WAYPOINTS:  # each waypoint costs an A* search when the route is built
            raise MazeError(
                f"{where}.waypoints: {len(raw_waypoints)} waypoints; a patrol has at most {MAX_WAYPOINTS}"
            )
        waypoints = tuple(
            _parse_cell(w, rows, cols, f"{where}.waypoints[{j}]") for j, w in enumerate(raw_waypoints)
        )
        if MOTIONS[motion].needs_waypoints and not waypoints:
            raise MazeError(f"{where}.waypoints: a {motion} needs at least one waypoint")
        motions[cell] = DynamicObstacle(cell, motion, waypoints)

    maze = Maze(walls, starts[0], goals[0], list(motions.values()), name=str(name), seed=seed)
    _validate_maze(maze, source)
    return maze


def _validate_maze(maze: Maze, source: str) -> None:  # noqa: C901 (one check a line of the maze rules, in the order docs/design.md lists them)
    rows, cols = maze.shape
    if not (MIN_SIZE <= rows <= MAX_SIZE and MIN_SIZE <= cols <= MAX_SIZE):
        raise MazeError(
            f"{source}: the grid is {rows}x{cols}; rows and cols must each be between {MIN_SIZE} and {MAX_SIZE}"
        )
    for label, cell in (("start", maze.start), ("goal", maze.goal)):
        if not (0 <= cell[0] < rows and 0 <= cell[1] < cols):
            raise MazeError(f"{source}: the {label} {list(cell)} is outside the grid")
        if maze.walls[cell]:
            raise MazeError(f"{source}: the {label} {list(cell)} is on a wall")
    if maze.start == maze.goal:
        raise MazeError(f"{source}: start and goal are the same cell; move one of them")
    seen: set[Cell] = set()
    for i, obstacle in enumerate(maze.obstacles):
        where = f"{source}: dynamic obstacle {i} at {list(obstacle.cell)}"
        if obstacle.motion not in MOTIONS:
            raise MazeError(f"{where}: unknown motion {obstacle.motion!r}; use one of {', '.join(MOTIONS)}")
        if not (0 <= obstacle.cell[0] < rows and 0 <= obstacle.cell[1] < cols):
            raise MazeError(f"{where}: is outside the grid")
        if maze.walls[obstacle.cell]:
            raise MazeError(f"{where}: is on a wall")
        if obstacle.cell in (maze.start, maze.goal):
            raise MazeError(f"{where}: is on the start or the goal; move it to a free cell")
        if obstacle.cell in seen:
            raise MazeError(f"{where}: two obstacles share this cell")
        seen.add(obstacle.cell)
        for j, w in enumerate(obstacle.waypoints):
            if not (0 <= w[0] < rows and 0 <= w[1] < cols):
                raise MazeError(f"{where}: waypoint {j} {list(w)} is outside the grid")
            if maze.walls[w]:
                raise MazeError(f"{where}: waypoint {j} {list(w)} is on a wall")
        problem = MOTIONS[obstacle.motion].problem(maze.walls, obstacle)
        if problem is not None:
            raise MazeError(f"{where}: {problem}")
    if astar(maze.walls, maze.start, maze.goal) is None:
        raise MazeError(
            f"{source}: the goal {list(maze.goal)} cannot be reached from the start {list(maze.start)}; open a path through the walls"
        )
