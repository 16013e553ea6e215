"""Why the network alone fails: what its greedy test episodes did, and its greedy walk on the
static maze, in plain words.

When the periodic greedy test fails (most of its episodes miss the goal, or it stays far below
the training goal rate), the train view asks this module what the network does by itself. Two
views: ``collisions_of`` sums up the test episodes that ran into an obstacle (which one, where,
at which step), and the walk follows the greedy action of every cell (the Q map's arrows) from
the start over the walls only — what the test episodes do when no obstacle is in the way — and
stops at the first of: the goal, a blocked move (under ``blocked_move: stay`` the agent stays put
and, the policy being deterministic, repeats it until the step limit) or a cell it has stood on
before (a loop). Pure numpy over the maze and the greedy table.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sim.constants import Cell
from sim.moves import FREE, classify_move, move_target

#: A greedy test this many points under the training goal rate calls for an explanation.
GAP_POINTS = 30.0
#: ... and so does a greedy test whose goal rate (0..100) is under this, whatever the training's.
FAILING_RATE = 50.0


@dataclass(frozen=True)
class Collisions:
    """The greedy test episodes that ran into an obstacle, and where most of them did."""

    episodes: int
    """Test episodes in the test."""
    hits: int
    """Of them, ended by an obstacle."""
    motion: str | None
    """The motion of the obstacle most of them met (``patrol``, ``random_walk``, ``static``)."""
    cell: Cell
    """Where most of them met it."""
    at_cell: int
    """How many met it there."""
    steps: tuple[int, ...]
    """The steps at which those met it, in order."""


def collisions_of(endings) -> Collisions | None:
    """Sum up the test episodes of ``endings`` (``PeriodicEvaluator`` rows' ``endings``: reason,
    steps, cell, motion) that hit an obstacle; None when none did."""
    endings = list(endings or ())
    hits = [e for e in endings if e.get("reason") == "dynamic"]
    if not hits:
        return None
    where: dict[tuple, list[int]] = {}
    for e in hits:
        where.setdefault((e.get("motion"), tuple(e["cell"])), []).append(int(e["steps"]))
    (motion, cell), steps = max(where.items(), key=lambda item: len(item[1]))
    return Collisions(len(endings), len(hits), motion, cell, len(steps), tuple(sorted(steps)))


@dataclass(frozen=True)
class Diagnosis:
    """Why the last greedy test failed: the collisions when most failed episodes ran into an
    obstacle, else the greedy walk on the static maze (a blocked move, a loop, or the goal)."""

    walk: GreedyWalk | None
    collisions: Collisions | None = None

    @property
    def kind(self) -> str:
        """``obstacle``, or the walk's ``blocked`` / ``loop`` / ``goal``."""
        return "obstacle" if self.collisions is not None else self.walk.kind


@dataclass(frozen=True)
class GreedyWalk:
    """Where the greedy walk from the start ended: ``kind`` is ``goal``, ``blocked`` or ``loop``."""

    kind: str
    cell: Cell
    """The goal, the cell of the blocked move, or the cell where the loop closes."""
    action: int | None = None
    """The blocked move (``blocked``)."""
    path: tuple[Cell, ...] = ()
    """The cells walked, the start first."""
    loop: tuple[Cell, ...] = ()
    """The cells of the loop (``loop``), in walking order."""


def greedy_walk(walls: np.ndarray, start: Cell, goal: Cell, greedy: np.ndarray) -> GreedyWalk:
    """Follow ``greedy[row, col]`` (an action per cell) from ``start`` over the static ``walls``."""
    cell, path, seen = tuple(start), [tuple(start)], {tuple(start): 0}
    while True:
        action = int(greedy[cell])
        if classify_move(walls, cell, action) != FREE:
            return GreedyWalk("blocked", cell, action, tuple(path))
        cell = move_target(cell, action)
        if cell == tuple(goal):
            return GreedyWalk("goal", cell, None, tuple(path + [cell]))
        if cell in seen:
            return GreedyWalk("loop", cell, None, tuple(path + [cell]), tuple(path[seen[cell] :]))
        seen[cell] = len(path)
        path.append(cell)


def needs_explaining(
    training_rate: float | None, test_rate: float | None, episodes: int, window: int
) -> bool:
    """True when the greedy test (0..100) fails: under ``FAILING_RATE``, or ``GAP_POINTS`` or
    more under the training goal rate (0..100, over the last ``window`` episodes) once
    ``episodes`` fill that window (a rate over a few episodes says little)."""
    if test_rate is None:
        return False
    if test_rate < FAILING_RATE:
        return True
    if training_rate is None or episodes < window:
        return False
    return training_rate - test_rate >= GAP_POINTS


def diagnose(walk: GreedyWalk, endings) -> Diagnosis:
    """The ``Diagnosis`` of a failed test: its collisions when they are most of its failed
    episodes (an obstacle is what stops it), else ``walk``."""
    collisions = collisions_of(endings)
    failed = sum(1 for e in endings or () if e.get("reason") != "goal")
    if collisions is not None and 2 * collisions.hits > failed:
        return Diagnosis(walk, collisions)
    return Diagnosis(walk)
