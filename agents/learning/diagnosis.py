"""Why the network alone fails: its greedy walk on the static maze, in plain words.

When the periodic greedy test stays far below the training goal rate, the train view asks this
module what the network does by itself. The walk follows the greedy action of every cell (the
Q map's arrows) from the start over the walls only — what the test episodes do when no obstacle
is in the way — and stops at the first of: the goal, a blocked move (under ``blocked_move:
stay`` the agent stays put and, the policy being deterministic, repeats it until the step limit)
or a cell it has stood on before (a loop). Pure numpy over the maze and the greedy table.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sim.constants import Cell
from sim.moves import FREE, classify_move, move_target

#: A greedy test this many points under the training goal rate calls for an explanation.
GAP_POINTS = 30.0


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
    """True when the greedy test (0..100) is ``GAP_POINTS`` or more under the training goal rate
    (0..100, over the last ``window`` episodes), once ``episodes`` fill that window (a rate over
    a few episodes says little)."""
    if training_rate is None or test_rate is None or episodes < window:
        return False
    return training_rate - test_rate >= GAP_POINTS
