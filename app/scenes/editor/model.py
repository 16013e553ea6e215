"""``EditorModel``: the maze being edited, with undo / redo. Plain data, no pygame.

The model always has a start and a goal (a blank maze puts them in opposite corners); it may
be invalid while being edited (a patrol without waypoints, a walled-in goal): ``to_maze()``
builds it and ``problem()`` says why it cannot be used, in ``Maze.validate``'s words.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sim.astar import shortest_path
from sim.constants import MAX_SIZE, MIN_SIZE, Cell
from sim.maze import DynamicObstacle, Maze, MazeError
from sim.motions import MOTIONS

UNDO_LIMIT = 200


@dataclass(frozen=True)
class Snapshot:
    """One undo step: the whole editable state."""

    walls: bytes
    shape: tuple[int, int]
    start: Cell
    goal: Cell
    obstacles: tuple[tuple[Cell, str, tuple[Cell, ...]], ...]
    name: str
    seed: int | None


class EditorModel:
    """A mutable maze with undo / redo."""

    def __init__(self, maze: Maze | None = None, rows: int = 12, cols: int = 12):
        self.undo_stack: list[Snapshot] = []
        self.redo_stack: list[Snapshot] = []
        if maze is None:
            self._set_blank(rows, cols)
        else:
            self._set_maze(maze)

    # ------------------------------------------------------------------ whole-maze changes
    def _set_blank(self, rows: int, cols: int) -> None:
        if not (MIN_SIZE <= rows <= MAX_SIZE and MIN_SIZE <= cols <= MAX_SIZE):
            raise MazeError(
                f"rows and cols must each be between {MIN_SIZE} and {MAX_SIZE}, got {rows}x{cols}"
            )
        self.walls = np.zeros((rows, cols), dtype=bool)
        self.start: Cell = (0, 0)
        self.goal: Cell = (rows - 1, cols - 1)
        self.obstacles: dict[Cell, tuple[str, tuple[Cell, ...]]] = {}
        self.name = f"blank-{rows}x{cols}"
        self.seed: int | None = None

    def _set_maze(self, maze: Maze) -> None:
        self.walls = np.array(maze.walls, dtype=bool)
        self.start, self.goal = maze.start, maze.goal
        self.obstacles = {o.cell: (o.motion, tuple(o.waypoints)) for o in maze.obstacles}
        self.name = maze.name
        self.seed = maze.seed

    def load(self, maze: Maze) -> None:
        """Replace the maze (undoable)."""
        self.begin()
        self._set_maze(maze)

    def blank(self, rows: int, cols: int) -> None:
        """Replace the maze with an empty grid (undoable)."""
        snap = self.snapshot()
        self._set_blank(rows, cols)
        self._push_undo(snap)

    @property
    def rows(self) -> int:
        """Grid rows."""
        return int(self.walls.shape[0])

    @property
    def cols(self) -> int:
        """Grid columns."""
        return int(self.walls.shape[1])

    # ------------------------------------------------------------------ undo / redo
    def snapshot(self) -> Snapshot:
        """The current state."""
        obstacles = tuple(sorted((cell, m, w) for cell, (m, w) in self.obstacles.items()))
        return Snapshot(
            self.walls.tobytes(), self.walls.shape, self.start, self.goal, obstacles, self.name, self.seed
        )

    def restore(self, snap: Snapshot) -> None:
        """Set the state to ``snap``."""
        self.walls = np.frombuffer(snap.walls, dtype=bool).reshape(snap.shape).copy()
        self.start, self.goal = snap.start, snap.goal
        self.obstacles = {cell: (m, w) for cell, m, w in snap.obstacles}
        self.name, self.seed = snap.name, snap.seed

    def _push_undo(self, snap: Snapshot) -> None:
        self.undo_stack.append(snap)
        del self.undo_stack[:-UNDO_LIMIT]
        self.redo_stack.clear()

    def begin(self) -> None:
        """Record the state before a change (a stroke or an action) for undo."""
        self._push_undo(self.snapshot())

    def end(self) -> None:
        """After a change: drop the undo step again if nothing changed."""
        if self.undo_stack and self.undo_stack[-1] == self.snapshot():
            self.undo_stack.pop()

    def undo(self) -> bool:
        """Go back one change; False when there is none."""
        if not self.undo_stack:
            return False
        self.redo_stack.append(self.snapshot())
        self.restore(self.undo_stack.pop())
        return True

    def redo(self) -> bool:
        """Re-apply an undone change; False when there is none."""
        if not self.redo_stack:
            return False
        self.undo_stack.append(self.snapshot())
        self.restore(self.redo_stack.pop())
        return True

    # ------------------------------------------------------------------ cell edits
    def inside(self, cell: Cell) -> bool:
        """True for a cell of the grid."""
        return 0 <= cell[0] < self.rows and 0 <= cell[1] < self.cols

    def paint_wall(self, cell: Cell) -> bool:
        """Make ``cell`` a wall (not on the start, goal or an obstacle); True if it changed."""
        if (
            not self.inside(cell)
            or self.walls[cell]
            or cell in (self.start, self.goal)
            or cell in self.obstacles
        ):
            return False
        self.walls[cell] = True
        return True

    def erase(self, cell: Cell) -> bool:
        """Remove a wall, an obstacle or a waypoint from ``cell``; True if something changed."""
        if not self.inside(cell):
            return False
        changed = False
        if self.walls[cell]:
            self.walls[cell] = False
            changed = True
        if cell in self.obstacles:
            del self.obstacles[cell]
            changed = True
        for key, (motion, waypoints) in list(self.obstacles.items()):
            if cell in waypoints:
                self.obstacles[key] = (motion, tuple(w for w in waypoints if w != cell))
                changed = True
        return changed

    def set_start(self, cell: Cell) -> bool:
        """Move the start to ``cell`` (clearing a wall or obstacle there); not onto the goal."""
        if not self.inside(cell) or cell == self.goal or cell == self.start:
            return False
        self.walls[cell] = False
        self.obstacles.pop(cell, None)
        self.start = cell
        return True

    def set_goal(self, cell: Cell) -> bool:
        """Move the goal to ``cell`` (clearing a wall or obstacle there); not onto the start."""
        if not self.inside(cell) or cell == self.start or cell == self.goal:
            return False
        self.walls[cell] = False
        self.obstacles.pop(cell, None)
        self.goal = cell
        return True

    def place_obstacle(self, cell: Cell, motion: str = "random_walk") -> bool:
        """Put a dynamic obstacle on a free ``cell``; True if placed."""
        if motion not in MOTIONS:
            raise MazeError(f"unknown motion {motion!r}; use one of {', '.join(MOTIONS)}")
        if not self.inside(cell) or cell in (self.start, self.goal) or cell in self.obstacles:
            return False
        self.walls[cell] = False
        self.obstacles[cell] = (motion, ())
        return True

    def move_obstacle(self, cell: Cell, target: Cell) -> bool:
        """Move the obstacle on ``cell`` (motion and waypoints kept) to a free ``target``; True if moved."""
        if cell not in self.obstacles or not self.free(target):
            return False
        self.obstacles[target] = self.obstacles.pop(cell)
        return True

    def free(self, cell: Cell) -> bool:
        """True for a cell inside the grid with no wall, start, goal or obstacle (where a drag may drop)."""
        return (
            self.inside(cell)
            and not self.walls[cell]
            and cell not in (self.start, self.goal)
            and cell not in self.obstacles
        )

    def set_motion(self, cell: Cell, motion: str) -> bool:
        """Change the motion model of the obstacle on ``cell``."""
        if cell not in self.obstacles or motion not in MOTIONS or self.obstacles[cell][0] == motion:
            return False
        self.obstacles[cell] = (motion, self.obstacles[cell][1])
        return True

    def add_waypoint(self, obstacle: Cell, cell: Cell) -> bool:
        """Append ``cell`` to the patrol waypoints of the obstacle on ``obstacle`` (it becomes a patrol)."""
        if obstacle not in self.obstacles or not self.inside(cell) or self.walls[cell]:
            return False
        _, waypoints = self.obstacles[obstacle]
        if waypoints and waypoints[-1] == cell:
            return False
        self.obstacles[obstacle] = ("patrol", waypoints + (cell,))
        return True

    def clear_waypoints(self, obstacle: Cell) -> bool:
        """Remove every waypoint of the obstacle on ``obstacle``."""
        if obstacle not in self.obstacles or not self.obstacles[obstacle][1]:
            return False
        self.obstacles[obstacle] = (self.obstacles[obstacle][0], ())
        return True

    # ------------------------------------------------------------------ the maze
    def to_maze(self) -> Maze:
        """The edited maze (not validated)."""
        obstacles = [
            DynamicObstacle(cell, motion, waypoints) for cell, (motion, waypoints) in self.obstacles.items()
        ]
        return Maze(self.walls.copy(), self.start, self.goal, obstacles, name=self.name, seed=self.seed)

    def problem(self) -> str | None:
        """Why the maze cannot be used (``Maze.validate``'s message), or ``None`` when it is valid."""
        try:
            self.to_maze().validate(source=self.name)
        except MazeError as exc:
            return str(exc)
        return None

    def shortest_path(self) -> list[Cell] | None:
        """The static A* path from start to goal (``sim.astar.shortest_path``, as every view draws it), or ``None``."""
        return shortest_path(self.walls, self.start, self.goal)


def bresenham(a: Cell, b: Cell) -> list[Cell]:
    """Cells on the line from ``a`` to ``b`` inclusive (so a fast drag leaves no gaps)."""
    (r0, c0), (r1, c1) = a, b
    dr, dc = abs(r1 - r0), abs(c1 - c0)
    sr, sc = (1 if r1 > r0 else -1), (1 if c1 > c0 else -1)
    err = dc - dr
    cells = []
    while True:
        cells.append((r0, c0))
        if (r0, c0) == (r1, c1):
            return cells
        e2 = 2 * err
        if e2 > -dr:
            err -= dr
            c0 += sc
        if e2 < dc:
            err += dc
            r0 += sr
