"""What the report's tables read: the cells of a study, indexed, and the per-run metrics.

The cells come from the study's read model (``agents.study.results``); a :class:`Metric`
says how to read one of the paper's four per-run numbers from a run, in the test and in
training.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

from agents.study.results import CellResults, RunRecord
from agents.study.stats import mean_sd

Getter = Callable[[RunRecord], float]


@dataclass(frozen=True)
class Metric:
    """One of the paper's per-run numbers (Tables 6 and 7): how to read it from a run."""

    key: str
    """The paper's name for it (``agents.study.paper_numbers``)."""
    label: str
    test: Getter
    """Its value over a run's test episodes."""
    train: Getter
    """Its value over a run's training episodes."""
    digits: int
    ratio_up: bool
    """DDQNA over DDQN* the paper's way: a / b when higher is better, else b / a."""


VISITED = Metric(
    "visited",
    "Visited cells (%)",
    lambda r: r.test.get("visited_pct_mean"),
    lambda r: r.train_mean("visited_pct"),
    2,
    True,
)
STEPS = Metric(
    "steps", "Average steps", lambda r: r.test.get("steps_mean"), lambda r: r.train_mean("steps"), 2, False
)
SECONDS = Metric(
    "seconds",
    "Time per episode (s)",
    lambda r: r.test.get("seconds_mean"),
    lambda r: r.train_mean("seconds"),
    4,
    False,
)
GOAL = Metric(
    "goal",
    "Reached goal (%)",
    lambda r: 100 * r.test["goal_rate"],
    lambda r: 100 * r.train_goal_rate,
    1,
    True,
)
#: the rows of the paper's Tables 6 and 7, in its order
METRICS = (VISITED, STEPS, SECONDS, GOAL)


class CellIndex:
    """The cells of a study, indexed by (maze, cell label), in the study's order."""

    def __init__(self, cells: list[CellResults]):
        self.cells = cells
        self.mazes = list(dict.fromkeys(c.maze for c in cells))
        self.labels = list(dict.fromkeys(c.cell for c in cells))
        self.by_key = {(c.maze, c.cell): c for c in cells}

    def get(self, maze: str, label: str) -> CellResults | None:
        """The cell of ``label`` on ``maze``, if the study has it."""
        return self.by_key.get((maze, label))


def cell_value(cell: CellResults | None, getter: Getter) -> tuple[float, float]:
    """Mean and sd over the cell's seeds of ``getter(run)``; NaNs for a missing cell."""
    if cell is None:
        return math.nan, math.nan
    return mean_sd(getter(r) for r in cell.runs)
