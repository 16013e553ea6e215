"""Obstacle motions as objects: one class per way a dynamic obstacle moves (MiniGrid's habit
of one class per world object).

A maze file names an obstacle's motion (``motion: patrol``); ``MOTIONS`` maps each name to
its class, so the file format, the editor's menu, the generator and the env all follow this
registry. An env builds one bound motion per obstacle (``motion_for``); each keeps its
obstacle's phase — two integers, saved in checkpoints as ``patrol_index`` and ``patrol_dir``
for every motion — and answers two questions, from the same rule:

- ``step(cell, rng, occupied)``: where the obstacle goes on the env's step 5
  (docs/algorithm.md, section 1);
- ``next_cells(cell)``: every cell that step may enter next. The observation's
  ``obstacle_reach``, the move mask's ``mask_obstacles`` and the planners all read it, so
  what they avoid is what the env can do.

Adding a motion is one class here with ``@register`` (plus its words in the editor's menu,
``app/scenes/editor/tools.py``); nothing else names the motions one by one.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from sim.astar import astar
from sim.constants import DELTAS, N_ACTIONS, Cell
from sim.moves import FREE, classify_move, move_target

#: A patrol visits at most this many waypoints (a 64x64 maze has 4096 cells).
MAX_WAYPOINTS = 4096

#: name -> motion class, in the order menus and messages list them (registration order).
MOTIONS: dict[str, type[Motion]] = {}


def register(cls: type[Motion]) -> type[Motion]:
    """Class decorator: make ``cls`` a motion the maze files, the editor and the env know."""
    if cls.name in MOTIONS or any(m.letter == cls.letter for m in MOTIONS.values()):
        raise ValueError(f"motion {cls.name!r} or its letter {cls.letter!r} is taken")
    MOTIONS[cls.name] = cls
    return cls


@dataclass
class Ground:
    """What every motion of one maze reads: the walls (as nested lists, fastest for
    ``classify_move``), the goal, and a cache of the random walk's moves per cell."""

    walls: np.ndarray
    goal: Cell
    walls_list: list[list[bool]] = field(init=False)
    _walk_moves: dict[Cell, list[Cell]] = field(init=False, default_factory=dict)

    def __post_init__(self) -> None:
        self.walls_list = self.walls.tolist()

    def free_step(self, cell: Cell, action: int) -> bool:
        """True when an obstacle on ``cell`` may take ``action`` by the static rules: the move
        rule against walls, and never onto the goal (an obstacle never waits there)."""
        return classify_move(self.walls_list, cell, action) == FREE and move_target(cell, action) != self.goal

    def walk_moves(self, cell: Cell) -> list[Cell]:
        """The neighbours a random walk on ``cell`` may enter by the static rules, in action
        order (cached: the caller must not change the list)."""
        moves = self._walk_moves.get(cell)
        if moves is None:
            moves = self._walk_moves[cell] = [
                move_target(cell, a) for a in range(N_ACTIONS) if self.free_step(cell, a)
            ]
        return moves


class Motion:
    """How one obstacle moves. A subclass sets the class attributes and overrides ``step``
    and ``next_cells`` (and ``start_phase`` / ``problem`` when it has a phase or rules)."""

    #: the name maze files use (``motion: ...``)
    name: ClassVar[str]
    #: the letter drawn on the obstacle in every view; never one of the grid's ``.#SGO``
    letter: ClassVar[str]
    #: a few words for legends ("R random walk, P patrol, ...")
    words: ClassVar[str]
    #: the maze file must give it at least one waypoint
    needs_waypoints: ClassVar[bool] = False

    def __init__(self, ground: Ground, obstacle: Any):
        self.ground = ground
        #: the ``DynamicObstacle`` this motion moves (its start cell and waypoints)
        self.obstacle = obstacle
        self.index, self.direction = self.start_phase()

    @classmethod
    def problem(cls, walls: np.ndarray, obstacle: Any) -> str | None:
        """What makes this obstacle unusable on ``walls`` (one sentence), or ``None``."""
        if cls.needs_waypoints and not obstacle.waypoints:
            return f"a {cls.name} needs at least one waypoint"
        return None

    def start_phase(self) -> tuple[int, int]:
        """The phase at the episode's start (``reset`` goes back to it)."""
        return 0, 1

    def reset(self) -> None:
        """Back to the start phase (the env puts the obstacle back on its start cell)."""
        self.index, self.direction = self.start_phase()

    def phase_ok(self, index: int, direction: int) -> bool:
        """True when this motion can be in the phase ``(index, direction)`` (a checkpoint's
        saved phase is checked before the env takes it)."""
        return (index, direction) == self.start_phase()

    def step(self, cell: Cell, rng: np.random.Generator, occupied: Sequence[Cell]) -> Cell:
        """The obstacle's cell after its move from ``cell``; ``occupied`` holds every obstacle's
        cell (this one's included). Only a random motion draws from ``rng``."""
        return cell

    def next_cells(self, cell: Cell) -> list[Cell]:
        """Every cell ``step`` may move the obstacle to from ``cell`` now (other obstacles
        ignored, which only adds cells); empty when it stays."""
        return []


@register
class RandomWalk(Motion):
    """One uniformly random allowed neighbour a step (the corner rule against walls, never
    the goal, never another obstacle's cell); stays when none is allowed."""

    name = "random_walk"
    letter = "R"
    words = "random walk"

    def step(self, cell: Cell, rng: np.random.Generator, occupied: Sequence[Cell]) -> Cell:
        options = self.ground.walk_moves(cell)
        if len(occupied) > 1:  # a neighbour is never the obstacle's own cell
            options = [o for o in options if o not in occupied]
        if options:
            cell = options[int(rng.integers(len(options)))]
        return cell

    def next_cells(self, cell: Cell) -> list[Cell]:
        return list(self.ground.walk_moves(cell))


def patrol_route(walls: np.ndarray, cell: Cell, waypoints: Sequence[Cell]) -> list[Cell] | None:
    """The cells a patrol walks: the shortest path from ``cell`` through each waypoint in turn
    (``None`` when a leg has no path). Cached: the env, the maze check and the views share it."""
    key = (np.packbits(walls).tobytes(), walls.shape, tuple(cell), tuple(map(tuple, waypoints)))
    if key not in _ROUTES:
        if len(_ROUTES) > 1024:
            _ROUTES.clear()
        route = [tuple(cell)]
        for target in waypoints:
            leg = astar(walls, route[-1], tuple(target))
            if leg is None:
                route = None
                break
            route.extend(leg[1:])
        _ROUTES[key] = route
    route = _ROUTES[key]
    return None if route is None else list(route)


_ROUTES: dict[tuple, list[Cell] | None] = {}


@register
class Patrol(Motion):
    """Walks its route (``patrol_route``) one cell a step and turns back at either end. The
    phase is the route index and the direction (+1 or -1)."""

    name = "patrol"
    letter = "P"
    words = "patrol"
    needs_waypoints = True

    def __init__(self, ground: Ground, obstacle: Any):
        super().__init__(ground, obstacle)
        self.route = patrol_route(ground.walls, obstacle.cell, obstacle.waypoints) or []

    @classmethod
    def problem(cls, walls: np.ndarray, obstacle: Any) -> str | None:
        missing = super().problem(walls, obstacle)
        if missing is None and patrol_route(walls, obstacle.cell, obstacle.waypoints) is None:
            return "its waypoints cannot be reached from each other; move them"
        return missing

    def phase_ok(self, index: int, direction: int) -> bool:
        if len(self.route) < 2:
            return super().phase_ok(index, direction)
        return 0 <= index < len(self.route) and direction in (-1, 1)

    def _next_phase(self) -> tuple[int, int] | None:
        """The next (route index, direction), turning at an end; None on a route under 2 cells."""
        route = self.route
        if len(route) < 2:
            return None
        direction = self.direction
        j = self.index + direction
        if not 0 <= j < len(route):
            direction = -direction
            j = self.index + direction
        return j, direction

    def step(self, cell: Cell, rng: np.random.Generator, occupied: Sequence[Cell]) -> Cell:
        phase = self._next_phase()
        if phase is None:
            return cell
        self.index, self.direction = phase
        return self.route[self.index]

    def next_cells(self, cell: Cell) -> list[Cell]:
        phase = self._next_phase()
        return [] if phase is None else [self.route[phase[0]]]


@register
class Static(Motion):
    """Never moves."""

    name = "static"
    letter = "F"
    words = "fixed"


@register
class Bounce(Motion):
    """Straight on one cell a step; where the next cell is shut (a wall, the grid's edge, the
    goal, or a diagonal the corner rule forbids) it turns back and goes that way, and it stays
    when both ways are shut. It heads east, or towards its first waypoint other than its own
    cell (each coordinate's sign: one of the 8 directions); further waypoints are kept but
    unused, as a random walk's are, so a patrol switched to a bounce stays valid. The phase is
    its heading's action (``DELTAS``)."""

    name = "bounce"
    letter = "B"
    words = "bounce"

    def start_phase(self) -> tuple[int, int]:
        (r, c), towards = self.obstacle.cell, (0, 1)
        for wr, wc in self.obstacle.waypoints:
            if (wr, wc) != (r, c):
                towards = (int(np.sign(wr - r)), int(np.sign(wc - c)))
                break
        return DELTAS.index(towards), 1

    def phase_ok(self, index: int, direction: int) -> bool:
        return 0 <= index < N_ACTIONS and direction == 1

    def _move(self, cell: Cell) -> tuple[int, Cell]:
        """(heading, cell) after this step: on, else back, else stay."""
        for heading in (self.index, (self.index + N_ACTIONS // 2) % N_ACTIONS):
            if self.ground.free_step(cell, heading):
                return heading, move_target(cell, heading)
        return self.index, cell

    def step(self, cell: Cell, rng: np.random.Generator, occupied: Sequence[Cell]) -> Cell:
        self.index, cell = self._move(cell)
        return cell

    def next_cells(self, cell: Cell) -> list[Cell]:
        target = self._move(cell)[1]
        return [] if target == cell else [target]


def motion_for(ground: Ground, obstacle: Any) -> Motion:
    """The bound motion that moves ``obstacle`` on ``ground``."""
    return MOTIONS[obstacle.motion](ground, obstacle)


def motion_legend() -> str:
    """Each motion's letter and words in registry order: "R random walk, P patrol, F fixed"."""
    return ", ".join(f"{m.letter} {m.words}" for m in MOTIONS.values())


__all__ = [
    "MAX_WAYPOINTS",
    "MOTIONS",
    "Bounce",
    "Ground",
    "Motion",
    "Patrol",
    "RandomWalk",
    "Static",
    "motion_for",
    "motion_legend",
    "patrol_route",
    "register",
]
