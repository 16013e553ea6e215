"""Observations (docs/algorithm.md, section 3): ``position`` (the paper's) and ``local`` (beyond the paper).

They are pure functions of the maze and the episode's state at a cell, so the env, the Q map
of the GUI (the observation the agent *would* see on any cell) and the tests build them the
same way.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from sim.constants import Cell
from sim.options import (  # the sizes and checks, numpy-free for the command line's parser
    LOCAL_WINDOW,
    MAX_LOCAL_WINDOW,
    MAX_ONEHOT_CELLS,
    MAX_VISIT_CAP,
    OBSERVATIONS,
    VISIT_CAP,
    check_local_view,
    check_visit_cap,
    local_observation_size,
    observation_size,
)

__all__ = [
    "LOCAL_WINDOW",
    "MAX_LOCAL_WINDOW",
    "MAX_ONEHOT_CELLS",
    "MAX_VISIT_CAP",
    "OBSERVATIONS",
    "REACH_MARK",
    "VISIT_CAP",
    "check_local_view",
    "check_visit_cap",
    "local_observation_size",
    "observation_size",
]

#: the obstacles' window marks a cell an obstacle may enter next with this (an obstacle is 1)
REACH_MARK = 0.5


def position_observation(cell: Cell, shape: tuple[int, int]) -> np.ndarray:
    """``[row / (rows - 1), col / (cols - 1)]`` as float32 (the paper's observation)."""
    rows, cols = shape
    return np.array([cell[0] / max(rows - 1, 1), cell[1] / max(cols - 1, 1)], dtype=np.float32)


def onehot_observation(cell: Cell, shape: tuple[int, int]) -> np.ndarray:
    """Beyond the paper: a float32 vector of rows x cols zeros with a 1 at the agent's cell
    (row-major). Same information as ``position``, but neighbouring cells share no input, so the
    Q network does not carry one cell's values over to its neighbour (docs/results/blocked-move-diagnosis.md: a blocked
    move next to a wall inherits the neighbour's high Q and is repeated)."""
    rows, cols = shape
    out = np.zeros(rows * cols, dtype=np.float32)
    out[cell[0] * cols + cell[1]] = 1.0
    return out


def padded_walls(walls: np.ndarray, view: int) -> np.ndarray:
    """The wall grid padded by ``view // 2`` wall cells (outside the grid counts as wall), float32,
    so that a local window is one slice."""
    return np.pad(np.asarray(walls, dtype=bool), view // 2, constant_values=True).astype(np.float32)


def local_observation(
    cell: Cell,
    goal: Cell,
    shape: tuple[int, int],
    padded: np.ndarray,
    view: int,
    obstacles: Sequence[Cell],
    visits: Mapping[Cell, int],
    reach: Sequence[Cell] = (),
    visit_cap: int = VISIT_CAP,
) -> np.ndarray:
    """Goal direction and distance, then ``view`` x ``view`` egocentric windows of walls, of
    obstacles and of this episode's visits (count / ``visit_cap``, capped at 1: the revisit
    penalty made observable). ``padded`` is :func:`padded_walls` of the maze for this ``view``. ``reach``
    (the cells an obstacle may enter on its next move) is marked 0.5 in the obstacles' window,
    under the 1.0 of an obstacle itself."""
    r, c = cell
    gr, gc = goal
    rows, cols = shape
    dist = math.hypot(gr - r, gc - c)
    half = view // 2
    out = np.zeros(local_observation_size(view), dtype=np.float32)
    if dist > 0:
        out[0] = (gr - r) / dist
        out[1] = (gc - c) / dist
    out[2] = min(dist / max(math.hypot(rows - 1, cols - 1), 1.0), 1.0)
    n = view * view
    out[3 : 3 + n] = padded[r : r + view, c : c + view].ravel()
    for orow, ocol in reach:
        wr, wc = orow - r + half, ocol - c + half
        if 0 <= wr < view and 0 <= wc < view:
            out[3 + n + wr * view + wc] = REACH_MARK
    for orow, ocol in obstacles:
        wr, wc = orow - r + half, ocol - c + half
        if 0 <= wr < view and 0 <= wc < view:
            out[3 + n + wr * view + wc] = 1.0
    base = 3 + 2 * n
    # Loop over this episode's visited cells (a few dozen), not over the window's cells.
    for (vrow, vcol), count in visits.items():
        wr, wc = vrow - r + half, vcol - c + half
        if 0 <= wr < view and 0 <= wc < view:
            out[base + wr * view + wc] = min(count, visit_cap) / visit_cap
    return out
