"""The env's options (``EnvOptions``) and the observation sizes and checks (no numpy).

Everything here is what a run's settings say about its env, written once: each option's type
and range is its field's annotation, checked by pydantic (``CHECKED``); what depends on two
options is code. It imports no numpy, so the command line's parser can state the same defaults
and choices (``--obs``, the step limit) without loading numpy before ``--threads`` is applied;
``sim.env`` and ``sim.observations`` build the env and its observations from it.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Annotated, Any, Literal, get_type_hints

from annotated_types import Predicate
from pydantic import BaseModel, ConfigDict, Field, create_model

from infra.schema import Problem, allowed, checked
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
    return EnvOptions(obs="local", local_view=view).local_view


def check_visit_cap(cap: Any) -> int:
    """``cap`` as the local observation's visit cap, or ``ValueError``: an integer in
    [1, MAX_VISIT_CAP]."""
    return EnvOptions(obs="local", visit_cap=cap).visit_cap


#: What a blocked move (edge, wall, corner rule) does: ``stay`` keeps the agent in place (the
#: paper's tables, the default), ``collide`` ends the episode (the paper's sentence).
BLOCKED_MOVES = ("stay", "collide")
#: The longest episode an env (and so a run's settings) may ask for.
MAX_STEPS = 100_000


def _odd(value: int) -> bool:
    return value % 2 == 1


Reward = Annotated[Literal["shaped", "standard"], Field(description="'shaped' or 'standard'")]
Observation = Literal[OBSERVATIONS]
BlockedMove = Annotated[Literal[BLOCKED_MOVES], Field(description="'stay' or 'collide'")]
#: What the move mask keeps when it lets go of the obstacles' reach (``EnvOptions.mask_risk``).
MASK_RISKS = ("any", "reach", "reach-shortest", "reach-fresh")
MaskRisk = Annotated[
    Literal[MASK_RISKS], Field(description="'any', 'reach', 'reach-shortest' or 'reach-fresh'")
]
LocalView = Annotated[
    int,
    Field(ge=3, le=MAX_LOCAL_WINDOW, description=f"an odd integer in [3, {MAX_LOCAL_WINDOW}]"),
    Predicate(_odd),
]


@dataclass(frozen=True)
class EnvOptions:
    """Everything a ``MazeEnv`` is built with besides its maze, checked once here: a run's
    settings carry one of these (``AgentConfig.env``) to its training, test and evaluation envs
    and to the SB3 baselines' envs. Each default is written here and nowhere else."""

    reward: Reward = "shaped"
    """'shaped' (paper Eq. 1) or 'standard' (-1 a step)."""
    obs: Observation = "position"
    """The observation: 'position', 'local' or 'onehot' (``sim.observations``)."""
    max_steps: Annotated[int, Field(ge=1, le=MAX_STEPS)] = 1000
    """An episode ends (truncated, not terminated) after this many steps."""
    blocked_move: BlockedMove = "stay"
    """What a blocked move does (``BLOCKED_MOVES``)."""
    reward_config: RewardConfig | None = None
    """The reward's coefficients; None: the paper's (``RewardConfig()``)."""
    local_view: LocalView = LOCAL_WINDOW
    """The local observation's window side."""
    obstacle_reach: bool = False
    """The local observation also marks where each obstacle may move next (beyond the paper)."""
    mask_obstacles: bool = False
    """The move mask also rules out moves onto an obstacle or into its reach (beyond the paper)."""
    visit_cap: Annotated[int, Field(ge=1, le=MAX_VISIT_CAP)] = VISIT_CAP
    """The local observation's visit window counts up to this many visits (beyond the paper)."""
    mask_patience: Annotated[int, Field(ge=0, le=MAX_STEPS)] = 0
    """With ``mask_obstacles``: on a cell the agent has been on this many times this episode the
    mask no longer rules out moves near an obstacle (0: it always does; beyond the paper). The
    paper's 8 moves have no wait, so an agent the mask keeps from an obstacle in its way paces
    back and forth; with patience it takes the risk instead of pacing to the step limit."""
    mask_risk: MaskRisk = "any"
    """With ``mask_obstacles``: what the mask keeps when it lets go of the obstacles' reach (out
    of patience, or no safe move left). 'any': every move the static maze allows. 'reach': not a
    move onto an obstacle's own cell while another is left (a sure collision, where a move into
    its reach is a gamble). 'reach-shortest' and 'reach-fresh' (with ``mask_patience``): 'reach',
    and out of patience only the moves along a static shortest path to the goal, or into the
    least-visited cells, while one is left (beyond the paper)."""
    mask_corner_stay: bool = False
    """With ``mask_obstacles``: a diagonal that an obstacle blocks at its corner keeps the agent
    where it is (the corner rule), so the mask judges that move by the agent's own cell, not by
    the diagonal's target: it rules it out when an obstacle may step onto the agent (beyond the
    paper). Without it such a diagonal looked like a way past the obstacle. Only with
    ``blocked_move`` 'stay', which keeps the agent in place."""

    def __post_init__(self) -> None:
        if self.reward_config is None:
            object.__setattr__(self, "reward_config", RewardConfig())
        checked(CHECKED, {name: getattr(self, name) for name in CHECKED.model_fields}, _refusal)
        for name, changed, what in (
            ("local_view", self.local_view != LOCAL_WINDOW, "sets the local observation's windows"),
            ("obstacle_reach", self.obstacle_reach, "marks cells in the local observation"),
            ("visit_cap", self.visit_cap != VISIT_CAP, "sets the local observation's visit window"),
        ):
            if changed and self.obs != "local":
                raise ValueError(f"{name} {what}; this run uses obs {self.obs!r}")
        if self.mask_patience and not self.mask_obstacles:
            raise ValueError("mask_patience loosens mask_obstacles; set mask_obstacles too")
        if self.mask_corner_stay and not self.mask_obstacles:
            raise ValueError("mask_corner_stay changes what mask_obstacles rules out; set mask_obstacles too")
        if self.mask_corner_stay and self.blocked_move != "stay":
            raise ValueError(
                "mask_corner_stay judges a diagonal the corner rule keeps in place; under blocked_move "
                f"{self.blocked_move!r} that move ends the episode"
            )
        if self.mask_risk != "any" and not self.mask_obstacles:
            raise ValueError("mask_risk narrows what mask_obstacles lets go of; set mask_obstacles too")
        if self.mask_risk in ("reach-shortest", "reach-fresh") and not self.mask_patience:
            raise ValueError(
                f"mask_risk {self.mask_risk!r} chooses moves out of patience; set mask_patience too"
            )

    def with_(self, **changes: Any) -> "EnvOptions":
        """A copy with ``changes`` (checked); ``self`` when there are none."""
        return dataclasses.replace(self, **changes) if changes else self


def _schema() -> type[BaseModel]:
    """The options' types and ranges (their fields' annotations) as a strict pydantic model; a
    problem is reported for the first field in declaration order. The reward's coefficients are
    a ``RewardConfig`` built in code, not a setting from a file."""
    hints = get_type_hints(EnvOptions, include_extras=True)
    names = [f.name for f in dataclasses.fields(EnvOptions) if f.name != "reward_config"]
    return create_model(
        "EnvSettings", __config__=ConfigDict(strict=True), **{n: (hints[n], ...) for n in names}
    )


CHECKED = _schema()


def _refusal(problem: Problem) -> ValueError:
    """An option's problem as one line: ``max_steps must be an integer in [1, 100000], got 0``."""
    name = problem.loc[0]
    return ValueError(f"{name} must be {allowed(CHECKED.model_fields[name])}, got {problem.value!r}")


#: The options of an env nobody set anything for.
ENV_DEFAULTS = EnvOptions()
