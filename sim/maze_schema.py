"""The maze file's schema (``ddqna-maze/1``, docs/usage.md "Files") and the maze rules a
schema cannot state.

``MazeFile`` and ``ObstacleEntry`` state the file's shape for pydantic: the keys, their types,
the cell form ``[row, col]``, the known motions, at most ``MAX_WAYPOINTS`` waypoints; unknown
keys are refused. What depends on the grid is code: the grid's size and characters, one start
and one goal, each obstacle entry on an ``O`` of the grid, each motion's own rule
(``Motion.problem`` in ``sim.motions``) and a path from the start to the goal
(:func:`check_maze`, also run on mazes built in code). Every problem is one ``MazeError`` line
naming the file, the field as the file spells it (``dynamic_obstacles[0].waypoints[1]``, a
grid row by its file line) and what to write instead.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, PlainValidator, field_validator

from infra.schema import Problem, checked, key_problem, spell
from sim.astar import astar
from sim.constants import MAX_SIZE, MIN_SIZE, Cell
from sim.motions import MAX_WAYPOINTS, MOTIONS

FORMAT = "ddqna-maze/1"
GRID_CHARS = {".": "free", "#": "wall", "S": "start", "G": "goal", "O": "dynamic obstacle"}


class MazeError(ValueError):
    """An invalid maze or maze file; the message names where and how to fix it."""


def _cell(value: Any) -> Cell:
    # bool is an int to Python, but [true, 1] is no cell
    if not isinstance(value, (list, tuple)) or len(value) != 2 or any(type(v) is not int for v in value):
        raise ValueError(f"must be a cell [row, col] of two integers, got {value!r}")
    return (value[0], value[1])


FileCell = Annotated[Cell, PlainValidator(_cell)]
#: what the messages add to "field 'X' is missing"
MISSING = {
    "format": f"add `format: {FORMAT}` as the first line",
    "grid": "give the maze as rows of . # S G O",
    "cell": "give the obstacle's start as [row, col]",
}


#: What a problem of a kind says (``{text}``: a validator's own sentence), after the field's name or
#: place; any other kind: "must be" the field's description
WORDS = {
    "literal_error": f"is {{value!r}}; this program reads {FORMAT!r}",  # the format line, the one Literal
    # each waypoint costs an A* search when the route is built
    "too_long": "{actual_length} waypoints; a patrol has at most {max_length}",
    "value_error": "{text}",
    "model_type": "must be a mapping with cell, motion and optional waypoints",  # a dynamic_obstacles entry
}


class ObstacleEntry(BaseModel):
    """One entry of ``dynamic_obstacles``: the motion of the ``O`` on ``cell``."""

    model_config = ConfigDict(strict=True, extra="forbid")
    cell: FileCell
    motion: str = "random_walk"
    waypoints: list[FileCell] | None = Field(
        None, max_length=MAX_WAYPOINTS, description="a list of [row, col] cells"
    )

    @field_validator("motion", mode="before")
    @classmethod
    def _known_motion(cls, value: Any) -> Any:
        if not isinstance(value, str) or value not in MOTIONS:  # a registry: motions may be added
            raise ValueError(f"unknown motion {value!r}; use one of {', '.join(MOTIONS)}")
        return value


class MazeFile(BaseModel):
    """A maze file's top level."""

    model_config = ConfigDict(strict=True, extra="forbid")
    format: Literal["ddqna-maze/1"] = Field(description="")
    # absent: the file's stem; a number is text too (``name: 7``), ``null`` is not
    name: Annotated[str, BeforeValidator(lambda v: str(v) if type(v) is int else v)] = Field(
        None, description="text"
    )
    seed: int | None = Field(None, description="an integer")
    grid: Annotated[list[str], BeforeValidator(lambda v: v.splitlines() if isinstance(v, str) else v)] = (
        Field(description='a list of text rows like "S..#"')
    )
    dynamic_obstacles: list[ObstacleEntry] | None = Field(
        None, description="a list of {cell, motion, waypoints}"
    )


def _word(p: Problem, source: str, line_of: Callable[[int], str]) -> MazeError:
    """The problem as the maze files' one line."""
    parent, name = spell(p.loc[:-1]), p.loc[-1] if p.loc else ""
    keys = list(ObstacleEntry.model_fields if parent else MazeFile.model_fields)
    if (text := key_problem(p, keys, MISSING)) is not None:
        return MazeError(f"{source}: {text}")
    if not p.loc:
        return MazeError(
            f"{source}: the top level must be a mapping with `format:` and `grid:`, not a {type(p.value).__name__}"
        )
    if p.loc[0] == "grid" and len(p.loc) == 2:
        return MazeError(
            f'{source}: {line_of(p.loc[1])}: must be a quoted text row like "S..#", got {p.value!r}'
        )
    described = (MazeFile.model_fields | ObstacleEntry.model_fields).get(name)
    text = WORDS.get(p.kind, "must be {allowed}, got {value!r}").format(
        text=p.text, value=p.value, allowed=described and described.description, **p.ctx
    )
    return MazeError(f"{source}: {p.where}: {text}" if parent else f"{source}: field {name!r} {text}")


def parse_maze(data: Any, source: str, default_name: str, grid_lines: list[int] | None) -> dict[str, Any]:
    """A maze file's parsed YAML as ``Maze`` keyword arguments (obstacles as ``(cell, motion,
    waypoints)``), or ``MazeError``; ``grid_lines`` are the grid rows' file lines, for the messages."""
    if data is None:
        raise MazeError(
            f"{source}: the file is empty; a maze file needs at least `format: {FORMAT}` and a `grid:`"
        )

    def line_of(i: int) -> str:
        return (
            f"line {grid_lines[i]} (grid row {i})" if grid_lines and i < len(grid_lines) else f"grid row {i}"
        )

    file = checked(MazeFile, data, lambda p: _word(p, source, line_of))
    walls, start, goal, o_cells = _read_grid([row.strip() for row in file.grid], source, line_of)
    rows, cols = walls.shape
    entries: dict[Cell, tuple[int, ObstacleEntry]] = {}
    for i, entry in enumerate(file.dynamic_obstacles or []):
        (r, c), where = entry.cell, f"{source}: dynamic_obstacles[{i}].cell: {list(entry.cell)}"
        if entry.cell not in o_cells:
            outside = not (0 <= r < rows and 0 <= c < cols)
            why = (
                "is a wall; an obstacle must start on an O cell"
                if not outside and walls[r, c]
                else "has no O in the grid; put an O there or fix the cell"
            )
            raise MazeError(f"{where} {f'is outside the {rows}x{cols} grid' if outside else why}")
        if entry.cell in entries:
            raise MazeError(
                f"{where} is already described by dynamic_obstacles[{entries[entry.cell][0]}]; keep one entry per obstacle"
            )
        entries[entry.cell] = (i, entry)
    motions = {cell: (entry.motion, tuple(entry.waypoints or ())) for cell, (_, entry) in entries.items()}
    obstacles = [(cell, *motions.get(cell, ("random_walk", ()))) for cell in o_cells]
    names = {cell: f"dynamic_obstacles[{i}]" for cell, (i, _) in entries.items()}
    name = default_name if file.name is None else file.name
    return {
        "walls": walls,
        "start": start,
        "goal": goal,
        "obstacles": obstacles,
        "name": name,
        "seed": file.seed,
        "names": names,
    }


def _read_grid(
    grid: list[str], source: str, line_of: Callable[[int], str]
) -> tuple[np.ndarray, Cell, Cell, list[Cell]]:
    """The grid rows as (walls, start, goal, obstacle cells)."""
    cols = len(grid[0]) if grid else 0  # the size is check_maze's
    for r, row in enumerate(grid):
        if len(row) != cols:
            raise MazeError(
                f"{source}: {line_of(r)}: has {len(row)} cells but row 0 has {cols}; every row must be the same length"
            )
        if bad := re.search(r"[^.#SGO]", row):
            raise MazeError(
                f"{source}: {line_of(r)}: unknown character {bad.group()!r} at column {bad.start()}; use . free, # wall, S start, G goal, O obstacle"
            )
    chars = np.array([list(row) for row in grid])
    found = {ch: [(int(r), int(c)) for r, c in zip(*np.nonzero(chars == ch))] for ch in "SGO"}
    for label, char in (("start", "S"), ("goal", "G")):
        if len(found[char]) != 1:
            cells = ", ".join(f"[{r}, {c}]" for r, c in found[char])
            raise MazeError(
                f"{source}: field 'grid': "
                + (
                    f"{len(found[char])} {label}s at {cells}; keep exactly one {char}"
                    if found[char]
                    else f"there is no {label}; mark exactly one cell with {char}"
                )
            )
    return chars == "#", found["S"][0], found["G"][0], found["O"]


def check_maze(maze: Any, source: str, names: dict[Cell, str] | None = None) -> None:
    """``MazeError`` if ``maze`` (a ``Maze``) cannot be used: its size, start and goal, each
    obstacle's cell, waypoints and motion rule, and a path from the start to the goal. An
    obstacle is named by ``names`` (a file's ``dynamic_obstacles[i]``), else by its cell."""
    rows, cols = maze.shape

    def outside(cell: Cell) -> bool:
        return not (0 <= cell[0] < rows and 0 <= cell[1] < cols)

    if not (MIN_SIZE <= rows <= MAX_SIZE and MIN_SIZE <= cols <= MAX_SIZE):
        raise MazeError(
            f"{source}: the grid is {rows}x{cols}; rows and cols must each be between {MIN_SIZE} and {MAX_SIZE}"
        )
    for label, cell in (("start", maze.start), ("goal", maze.goal)):
        if outside(cell) or maze.walls[cell]:
            raise MazeError(
                f"{source}: the {label} {list(cell)} is {'outside the grid' if outside(cell) else 'on a wall'}"
            )
    if maze.start == maze.goal:
        raise MazeError(f"{source}: start and goal are the same cell; move one of them")
    cells = [o.cell for o in maze.obstacles]
    for i, obstacle in enumerate(maze.obstacles):
        named = obstacle.cell in (names or {})
        where = (
            f"{source}: {names[obstacle.cell] if named else f'dynamic obstacle {i} at {list(obstacle.cell)}'}"
        )
        if obstacle.motion not in MOTIONS:
            raise MazeError(f"{where}: unknown motion {obstacle.motion!r}; use one of {', '.join(MOTIONS)}")
        for j, cell in [(None, obstacle.cell)] + list(enumerate(obstacle.waypoints)):
            what = "" if j is None else f"waypoint {j} {list(cell)} "
            if outside(cell) or maze.walls[cell]:
                raise MazeError(f"{where}: {what}is {'outside the grid' if outside(cell) else 'on a wall'}")
        if obstacle.cell in (maze.start, maze.goal):
            raise MazeError(f"{where}: is on the start or the goal; move it to a free cell")
        if cells.count(obstacle.cell) > 1:
            raise MazeError(f"{where}: two obstacles share this cell")
        problem = MOTIONS[obstacle.motion].problem(maze.walls, obstacle)
        if problem is not None:  # the motion's own rule; in a file, a rule of its waypoints
            raise MazeError(f"{where}{'.waypoints' if named else ''}: {problem}")
    if astar(maze.walls, maze.start, maze.goal) is None:
        raise MazeError(
            f"{source}: the goal {list(maze.goal)} cannot be reached from the start {list(maze.start)}; open a path through the walls"
        )
