"""The env's options (``EnvOptions``) and the observation sizes and checks: plain Python.

Everything here is what a run's settings say about its env, written once. It imports no numpy,
so the command line's parser can state the same defaults and choices (``--obs``, the step
limit) without loading numpy before ``--threads`` is applied; ``sim.env`` and
``sim.observations`` build the env and its observations from it.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

from sim.rewards import RewardConfig

#: default side of the local observation's egocentric windows (at least 5x5)
LOCAL_WINDOW = 5
#: the largest window side accepted (a 21x21 window sees all of a 11x11 maze from any cell)
MAX_LOCAL_WINDOW = 21
#: visit counts in the local observation are divided by this and capped at 1 (the default of
#: the ``visit_cap`` setting: a cell visited 3 times and one visited 50 times look the same)
VISIT_CAP = 3
#: the largest ``visit_cap`` accepted
MAX_VISIT_CAP = 1000
OBSERVATIONS = ("position", "local", "onehot")
#: a one-hot observation of a maze larger than this many cells is refused (config check bound)
MAX_ONEHOT_CELLS = 1024


def local_observation_size(view: int = LOCAL_WINDOW) -> int:
    """Length of the ``local`` observation vector with ``view`` x ``view`` windows."""
    return 3 + 3 * view * view


def observation_size(obs: str, view: int = LOCAL_WINDOW, shape: tuple[int, int] | None = None) -> int:
    """Length of an observation vector of kind ``obs``; ``onehot`` needs the maze ``shape``
    (without it: the bound ``MAX_ONEHOT_CELLS``, for size checks made before a maze is known)."""
    if obs == "onehot":
        return shape[0] * shape[1] if shape else MAX_ONEHOT_CELLS
    return 2 if obs == "position" else local_observation_size(view)


def check_local_view(view: Any) -> int:
    """``view`` as a window side, or ``ValueError``: an odd integer in [3, MAX_LOCAL_WINDOW]."""
    if (
        not isinstance(view, int)
        or isinstance(view, bool)
        or view % 2 == 0
        or not 3 <= view <= MAX_LOCAL_WINDOW
    ):
        raise ValueError(f"local_view must be an odd integer in [3, {MAX_LOCAL_WINDOW}], got {view!r}")
    return view


def check_visit_cap(cap: Any) -> int:
    """``cap`` as the local observation's visit cap, or ``ValueError``: an integer in
    [1, MAX_VISIT_CAP]."""
    if not isinstance(cap, int) or isinstance(cap, bool) or not 1 <= cap <= MAX_VISIT_CAP:
        raise ValueError(f"visit_cap must be an integer in [1, {MAX_VISIT_CAP}], got {cap!r}")
    return cap


#: What a blocked move (edge, wall, corner rule) does: ``stay`` keeps the agent in place (the
#: paper's tables, the default), ``collide`` ends the episode (the paper's sentence).
BLOCKED_MOVES = ("stay", "collide")
#: The longest episode an env (and so a run's settings) may ask for.
MAX_STEPS = 100_000


@dataclass(frozen=True)
class EnvOptions:
    """Everything a ``MazeEnv`` is built with besides its maze, checked once here: a run's
    settings carry one of these (``AgentConfig.env``) to its training, test and evaluation envs
    and to the SB3 baselines' envs. Each default is written here and nowhere else."""

    reward: str = "shaped"
    """'shaped' (paper Eq. 1) or 'standard' (-1 a step)."""
    obs: str = "position"
    """The observation: 'position', 'local' or 'onehot' (``sim.observations``)."""
    max_steps: int = 1000
    """An episode ends (truncated, not terminated) after this many steps."""
    blocked_move: str = "stay"
    """What a blocked move does (``BLOCKED_MOVES``)."""
    reward_config: RewardConfig | None = None
    """The reward's coefficients; None: the paper's (``RewardConfig()``)."""
    local_view: int = LOCAL_WINDOW
    """The local observation's window side."""
    obstacle_reach: bool = False
    """The local observation also marks where each obstacle may move next (beyond the paper)."""
    mask_obstacles: bool = False
    """The move mask also rules out moves onto an obstacle or into its reach (beyond the paper)."""
    visit_cap: int = VISIT_CAP
    """The local observation's visit window counts up to this many visits (beyond the paper)."""

    def __post_init__(self) -> None:
        if self.reward_config is None:
            object.__setattr__(self, "reward_config", RewardConfig())
        if self.reward not in ("shaped", "standard"):
            raise ValueError(f"reward must be 'shaped' or 'standard', got {self.reward!r}")
        if self.obs not in OBSERVATIONS:
            raise ValueError(f"obs must be one of {', '.join(OBSERVATIONS)}, got {self.obs!r}")
        if self.blocked_move not in BLOCKED_MOVES:
            raise ValueError(f"blocked_move must be 'stay' or 'collide', got {self.blocked_move!r}")
        if type(self.max_steps) is not int or not 1 <= self.max_steps <= MAX_STEPS:
            raise ValueError(f"max_steps must be an integer in [1, {MAX_STEPS}], got {self.max_steps!r}")
        check_local_view(self.local_view)
        check_visit_cap(self.visit_cap)
        for name in ("obstacle_reach", "mask_obstacles"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"{name} must be true or false, got {getattr(self, name)!r}")
        for name, changed, what in (
            ("local_view", self.local_view != LOCAL_WINDOW, "sets the local observation's windows"),
            ("obstacle_reach", self.obstacle_reach, "marks cells in the local observation"),
            ("visit_cap", self.visit_cap != VISIT_CAP, "sets the local observation's visit window"),
        ):
            if changed and self.obs != "local":
                raise ValueError(f"{name} {what}; this run uses obs {self.obs!r}")

    def with_(self, **changes: Any) -> "EnvOptions":
        """A copy with ``changes`` (checked); ``self`` when there are none."""
        return dataclasses.replace(self, **changes) if changes else self


#: The options of an env nobody set anything for.
ENV_DEFAULTS = EnvOptions()
