"""What the app says, in words a student can read: algorithm names, cells, Q values, rewards.

Files and the command line keep their ids (``ddqna``, zero-based ``[row, col]``); the screen
shows names ("DDQNA (DDQN + A* guidance)"), cells counted from 1 ("row 7, column 2"), a
blocked move as "blocked" rather than ``-inf``, and no ``-0.0``.
"""

from __future__ import annotations

import math

#: The screen's name of each algorithm id (files and the command line keep the id).
ALGO_NAMES = {
    "ddqna": "DDQNA (DDQN + A* guidance)",
    "ddqn-star": "DDQN* (DDQN, shaped reward, no A*)",
    "ddqn": "DDQN (plain Double DQN)",
    "ppo": "PPO",
    "a2c": "A2C",
    "astar-static": "A* (static: blind to obstacles)",
    "astar-replan": "A* replanning around obstacles",
    "dstar-lite": "D* Lite",
}
#: Short names where room is tight (the algorithm menu).
ALGO_SHORT = {"ddqna": "DDQNA (+A*)", "ddqn-star": "DDQN*", "ddqn": "DDQN"}
#: One sentence per algorithm for the panel.
ALGO_EXPLAINED = {
    "ddqna": "while training, some moves come from A* (probability p), some are random (ε)",
    "ddqn-star": "while training, some moves are random (ε); no A* help",
    "ddqn": "while training, some moves are random (ε); −1 a step, no A* help",
}
#: How an episode ended, in words (the files keep the ``reason`` ids).
REASONS = {
    "goal": "reached the goal",
    "dynamic": "hit a moving obstacle",
    "wall": "hit a wall",
    "corner": "cut a wall's corner",
    "max_steps": "ran out of steps (the step limit)",
}
#: The same in one word or two (the replay's episode list).
REASONS_SHORT = {
    "goal": "goal",
    "dynamic": "obstacle",
    "wall": "wall",
    "corner": "corner",
    "max_steps": "step limit",
}
#: What p and ε mean, on screen.
P_EXPLAINED = "p: chance that a training move is A*'s shortest-path move (DDQNA only)"
EPSILON_EXPLAINED = "ε: chance of a random move; it shrinks each episode as the network learns"
#: How the shaped reward adds up (paper Eq. 1).
REWARD_EXPLAINED = (
    "Each step earns points: −5 a step, +10 closer to the goal, −20 nearer an obstacle, and −20 × n "
    "for a cell visited n times before (the revisit term); goal +100, collision −100. An episode's "
    "reward is the sum over its steps, so an agent that loops for 1000 steps sinks to large negatives."
)


def algo_name(algo: str) -> str:
    """The screen name of ``algo`` ("DDQNA (DDQN + A* guidance)" for ``ddqna``)."""
    return ALGO_NAMES.get(algo, algo)


def algo_short(algo: str) -> str:
    """A short screen name of ``algo`` (the algorithm menu)."""
    return ALGO_SHORT.get(algo, algo_name(algo))


def algo_from_short(label: str) -> str:
    """The id of a short name (the algorithm menu's choice back to an id)."""
    for algo, short in ALGO_SHORT.items():
        if label in (short, algo):
            return algo
    return label


def training_rate_label(algo: str) -> str:
    """What the training goal rate counts for ``algo``: A* and random moves only where they are used."""
    return "training (with A* and ε)" if algo == "ddqna" else "training (with ε)"


def cell_name(cell) -> str:
    """``(6, 1)`` as "row 7, column 2" (counted from 1, as a class counts)."""
    return f"row {int(cell[0]) + 1}, column {int(cell[1]) + 1}"


def fmt_number(value: float, decimals: int = 1, signed: bool = True) -> str:
    """``value`` rounded, never "-0.0"; "blocked" for a move the maze does not allow (-inf or NaN)."""
    if value is None or not math.isfinite(value):
        return "blocked"
    rounded = round(float(value), decimals) + 0.0  # + 0.0 turns -0.0 into 0.0
    if rounded == 0:
        return f"{0:.{decimals}f}"
    return f"{rounded:+.{decimals}f}" if signed else f"{rounded:.{decimals}f}"


def fmt_q(value: float) -> str:
    """One Q value for the readout ("blocked" for a blocked move)."""
    return fmt_number(value, 1)


def q_range_text(lo: float, hi: float, trained: bool = True) -> str:
    """The colour bar's two ends with as many decimals as tell them apart (an untrained network's
    values differ only in the second or third decimal); ``trained=False`` says so beside them."""
    if not (math.isfinite(lo) and math.isfinite(hi)):
        return "–"
    for decimals in (0, 1, 2, 3):
        a, b = fmt_number(lo, decimals), fmt_number(hi, decimals)
        if a != b:
            break
    return f"{a} … {b}" if trained else f"{a} … {b} (not trained yet)"
