"""The one move rule: where an action from a cell goes (docs/algorithm.md, section 1).

A move is **blocked** when its target is outside the grid (``edge``) or a wall (``wall``),
or when it is a diagonal whose two orthogonal cells are not both inside the grid and free
(``corner``: the corner rule of the paper's Figure 1). A move into a dynamic obstacle's cell
is ``obstacle``. Everything else is ``free``.

The env, A*, the guidance table, the planners, the obstacles' random walk and the action
mask all ask :func:`classify_move`; none of them spells the rule out again.
"""

from __future__ import annotations

from collections.abc import Container
from typing import Any

import numpy as np

from sim.constants import DELTAS, N_ACTIONS, Cell

FREE = "free"
EDGE = "edge"
WALL = "wall"
CORNER = "corner"
OBSTACLE = "obstacle"
#: The outcomes that keep the agent in place under ``blocked_move: stay``.
BLOCKED = (EDGE, WALL, CORNER)

_NO_CELLS: frozenset[Cell] = frozenset()


def classify_move(walls: Any, cell: Cell, action: int, obstacles: Container[Cell] = _NO_CELLS) -> str:
    """The outcome of ``action`` from ``cell``: ``free``, ``edge``, ``wall``, ``corner`` or ``obstacle``.

    ``walls`` is indexable as ``walls[row][col]`` (a nested list is fastest, a numpy bool
    array works too); ``obstacles`` holds the dynamic obstacles' cells, which block a
    diagonal's orthogonal cells like walls do (the corner rule) and make the target itself
    an ``obstacle`` move.
    """
    rows, cols = len(walls), len(walls[0])
    r, c = cell
    dr, dc = DELTAS[action]
    tr, tc = r + dr, c + dc
    if not (0 <= tr < rows and 0 <= tc < cols):
        return EDGE
    if walls[tr][tc]:
        return WALL
    if dr and dc and (walls[tr][c] or walls[r][tc] or (tr, c) in obstacles or (r, tc) in obstacles):
        return CORNER
    if (tr, tc) in obstacles:
        return OBSTACLE
    return FREE


def move_target(cell: Cell, action: int) -> Cell:
    """The cell ``action`` aims at from ``cell`` (it may be outside the grid)."""
    dr, dc = DELTAS[action]
    return cell[0] + dr, cell[1] + dc


def static_moves(walls: Any, cell: Cell) -> list[tuple[int, Cell]]:
    """The moves the static maze allows from ``cell`` as ``(action, target)``, in action order."""
    return [(a, move_target(cell, a)) for a in range(N_ACTIONS) if classify_move(walls, cell, a) == FREE]


def action_mask_table(walls: np.ndarray) -> np.ndarray:
    """``(rows, cols, 8)`` int8: 1 where the static maze allows the move from that cell
    (grid edge, walls and the corner rule against walls; the obstacles are not in it)."""
    walls_list = np.asarray(walls, dtype=bool).tolist()
    rows, cols = len(walls_list), len(walls_list[0])
    table = np.zeros((rows, cols, N_ACTIONS), dtype=np.int8)
    for r in range(rows):
        for c in range(cols):
            for action in range(N_ACTIONS):
                table[r, c, action] = classify_move(walls_list, (r, c), action) == FREE
    table.flags.writeable = False  # shared by every env on the same walls
    return table


def masked_argmax(q: np.ndarray, mask: np.ndarray | None) -> np.ndarray:
    """argmax over the last axis of ``q``, taken only where ``mask`` is 1 (a row whose mask is
    all 0, a boxed-in cell, falls back to plain argmax)."""
    if mask is None:
        return q.argmax(-1)
    allowed = np.asarray(mask, dtype=bool)
    allowed = allowed | ~allowed.any(-1, keepdims=True)
    return np.where(allowed, q, -np.inf).argmax(-1)
