"""Actions, their grid deltas, and the limits every layer shares."""

from __future__ import annotations

import math
from enum import IntEnum


class Action(IntEnum):
    """The eight moves, clockwise from north (docs/algorithm.md, section 1)."""

    N = 0
    NE = 1
    E = 2
    SE = 3
    S = 4
    SW = 5
    W = 6
    NW = 7


#: (d_row, d_col) of each action, indexed by ``Action``.
DELTAS: tuple[tuple[int, int], ...] = (
    (-1, 0),
    (-1, 1),
    (0, 1),
    (1, 1),
    (1, 0),
    (1, -1),
    (0, -1),
    (-1, -1),
)
#: Cost of each move: 1 orthogonal, sqrt(2) diagonal.
MOVE_COSTS: tuple[float, ...] = tuple(math.sqrt(2.0) if dr and dc else 1.0 for dr, dc in DELTAS)
N_ACTIONS = 8

MIN_SIZE = 3
MAX_SIZE = 64
MAX_MAZE_FILE_BYTES = 1 << 20

Cell = tuple[int, int]
