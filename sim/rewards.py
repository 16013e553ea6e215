"""The rewards (docs/algorithm.md, section 2) as pure functions: paper Eq. 1 (``shaped``) and ``standard``.

Both take the situation of one step — where the agent was, where it is now (the same cell
after a blocked move under ``blocked_move: stay``), how often it had visited that cell this
episode, and the dynamic obstacles' cells before they move — and return the reward's terms
by name, so the GUI can explain every reward. The step's reward is the sum of its terms.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from sim.constants import Cell


@dataclass(frozen=True)
class RewardConfig:
    """Coefficients of the shaped (paper Eq. 1) and standard rewards."""

    collision: float = -100.0
    """Whole reward of a step that ends in a collision (dynamic; under ``collide`` also wall, corner)."""
    goal: float = 100.0
    """Whole reward of the step that reaches the goal."""
    move: float = -5.0
    """Shaped: every step that does not end the episode, blocked or not."""
    closer: float = 10.0
    """Shaped: the move lowers the Euclidean distance to the goal."""
    obstacle_penalty: float = -20.0
    """Shaped: the move lowers the Euclidean distance to the nearest dynamic obstacle (term ``near_obstacle``)."""
    revisit: float = -20.0
    """Shaped: times n, the agent is on a cell it had already visited n times this episode."""
    standard_step: float = -1.0
    """Standard: every step that does not end the episode, blocked or not."""
    progress_reward: bool = False
    """Shaped, beyond the paper: the ``closer`` term becomes ``closer`` x the Euclidean
    distance gained (negative when the move goes away): potential-based shaping (Ng, Harada
    and Russell 1999) without the discount. A path's closer terms then sum to the same total
    whatever its length, so the step penalty makes the shortest path the best one; the
    paper's fixed +10 pays a staircase of short closer moves more than a straight diagonal."""


def distance(a: Cell, b: Cell) -> float:
    """Euclidean distance between two cells."""
    return math.hypot(a[0] - b[0], a[1] - b[1])


def nearest_distance(cell: Cell, others: Sequence[Cell]) -> float:
    """Euclidean distance from ``cell`` to the nearest of ``others`` (``inf`` when there are none)."""
    best = math.inf
    for other in others:  # a plain loop: this runs on every training step
        best = min(best, math.hypot(cell[0] - other[0], cell[1] - other[1]))
    return best


def shaped_terms(
    cfg: RewardConfig,
    before: Cell,
    after: Cell,
    goal: Cell,
    prior_visits: int,
    obstacles: Sequence[Cell],
) -> dict[str, float]:
    """Paper Eq. 1 for a step that does not end the episode.

    ``prior_visits`` is how often the agent had been on ``after`` before this step (0 for a
    new cell; a blocked move that keeps the agent in place visits its own cell again).
    ``obstacles`` are the dynamic obstacles' cells before they move.
    """
    terms = {"move": cfg.move}
    gained = distance(before, goal) - distance(after, goal)
    if cfg.progress_reward:
        if gained:
            terms["closer"] = cfg.closer * gained
    elif gained > 0:
        terms["closer"] = cfg.closer
    if obstacles and nearest_distance(after, obstacles) < nearest_distance(before, obstacles):
        terms["near_obstacle"] = cfg.obstacle_penalty
    if prior_visits:
        terms["revisit"] = cfg.revisit * prior_visits
    return terms


def standard_terms(cfg: RewardConfig) -> dict[str, float]:
    """The standard reward for a step that does not end the episode."""
    return {"step": cfg.standard_step}


def final_terms(cfg: RewardConfig, reason: str) -> dict[str, float]:
    """The whole reward of a step that ends the episode with ``reason`` (goal or a collision)."""
    return {"goal": cfg.goal} if reason == "goal" else {"collision": cfg.collision}


def step_terms(
    cfg: RewardConfig,
    mode: str,
    before: Cell,
    after: Cell,
    goal: Cell,
    visits: Mapping[Cell, int],
    obstacles: Sequence[Cell],
) -> dict[str, float]:
    """The terms of a step that does not end the episode under reward ``mode``
    (``shaped`` or ``standard``); ``visits`` are this episode's counts before the step."""
    if mode == "shaped":
        return shaped_terms(cfg, before, after, goal, visits.get(after, 0), obstacles)
    return standard_terms(cfg)
