"""Agent settings as one dataclass, loaded from YAML with unknown keys rejected.

Each algorithm's defaults (its reward and A* p) come from ``agents.learning.algorithms``.
Each setting's type and range is written on its field (``Annotated[int, Field(ge=1, le=4096)]``);
pydantic checks them through ``SETTINGS``, a model built from the fields. The env's settings
(reward, observation, step limit, blocked move, the local view's) are checked by
``sim.options.EnvOptions`` alone and the algorithm's name by the registry; what depends on several
settings is code (``AgentConfig._check_combinations``).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Annotated, Any, Literal, get_args, get_type_hints

import yaml
from pydantic import BaseModel, ConfigDict, Field, create_model

from agents.errors import AgentError
from agents.learning.algorithms import DEFAULT_ALGO, algorithm
from infra.schema import Problem, allowed, checked
from infra.yamlsafe import YamlFileError, read_yaml, safe_load
from sim.options import ENV_DEFAULTS, MAX_STEPS, VISIT_CAP, EnvOptions, observation_size
from sim.rewards import RewardConfig

#: Replay memory per run is refused above this many transitions (about 1.3 GB at 78-float local obs).
MAX_REPLAY_SIZE = 2_000_000
#: ... and above this many bytes, whatever the observation size (a 21x21 local view is 1326 floats).
MAX_REPLAY_BYTES = 1_500_000_000
#: Settings added after runs were first recorded, with the value every earlier run had. At that
#: value a setting is left out of a run's identity (its fingerprint, a study's "already finished"
#: check), so the runs, studies and checkpoints made before it existed still match their config.
#: Where DDQNA's guided action comes from (``guidance_planner``).
GuidancePlanner = Literal["static", "replan"]
GUIDANCE_PLANNERS = get_args(GuidancePlanner)
LATER_SETTINGS: dict[str, Any] = {
    "obstacle_reach": False,
    "mask_obstacles": False,
    "guidance_planner": "static",
    "visit_cap": VISIT_CAP,
    "mask_patience": 0,
    "mask_risk": "any",
    "mask_corner_stay": False,
}


def settings_identity(settings: dict[str, Any]) -> dict[str, Any]:
    """``settings`` (a config as plain data, e.g. ``run.yaml``'s) without the ``LATER_SETTINGS``
    at their earlier value: what two configs must share to be the same run."""
    return {k: v for k, v in settings.items() if not (k in LATER_SETTINGS and v == LATER_SETTINGS[k])}


#: How a run is tested unless it says otherwise: greedy test episodes after training, and a
#: periodic greedy evaluation every ``EVAL_EVERY`` episodes of ``EVAL_EPISODES`` episodes
#: (``RunSpec``, ``agents.learning.periodic_eval``, the ``train`` command's flags).
TEST_EPISODES = 100
EVAL_EVERY = 50
EVAL_EPISODES = 10
MAX_EPISODES = 1_000_000
MAX_CONFIG_BYTES = 1 << 20
MAX_STEPS_LIMIT = MAX_STEPS
#: a setting between 0 and 1 (rates, decays, the discount)
Probability = Annotated[float, Field(ge=0.0, le=1.0)]


@dataclass
class AgentConfig:
    """Everything that defines a training run besides the maze and the seed."""

    algo: str = DEFAULT_ALGO
    """Algorithm id, one of ``agents.learning.algorithms.ALGORITHMS``."""
    reward: str = ENV_DEFAULTS.reward
    """Reward of the env: 'shaped' (paper Eq. 1) or 'standard' (-1 a step)."""
    guidance_p: Probability = 0.5
    """Probability of taking the A* action when not exploring (paper Eq. 5 p); 0 = no A*."""
    guidance_decay: Probability = 1.0
    """p is multiplied by this after every episode (1.0: the paper's constant p; beyond the
    paper, < 1 hands the agent its own mistakes as training goes on)."""
    guidance_planner: GuidancePlanner = "static"
    """Where the guided action (probability p) comes from: 'static', the paper's A* on the
    walls (blind to the obstacles); beyond the paper, 'replan', ``astar-replan``'s move, planned
    every step around the obstacles' current and possible next cells."""
    obs: str = ENV_DEFAULTS.obs
    """Observation: 'position' (the paper's row/col), 'local' (goal vector and 5x5 windows) or,
    beyond the paper, 'onehot' (the agent's cell as a one-hot vector: no Q carried over
    between neighbouring cells; a policy is tied to one maze, like 'position')."""
    episodes: Annotated[int, Field(ge=1, le=MAX_EPISODES)] = 2000
    """Training episodes per maze (paper Table 5)."""
    max_steps: int = ENV_DEFAULTS.max_steps
    """Step limit of an episode (paper Table 5)."""
    blocked_move: str = ENV_DEFAULTS.blocked_move
    """What a blocked move (grid edge, wall, corner rule) does: 'stay' keeps the agent in
    place and the episode goes on (the paper's tables), 'collide' ends it (docs/algorithm.md, section 1)."""
    epsilon_start: Probability = 1.0
    """Initial exploration rate (paper Table 5)."""
    epsilon_end: Probability = 0.01
    """Lowest exploration rate (paper Table 5)."""
    epsilon_decay: Probability = 0.9977
    """Epsilon is multiplied by this after every episode (paper Table 5, Eq. 3)."""
    gamma: Probability = 0.99
    """Discount factor (paper Table 5)."""
    target_update_every: Annotated[int, Field(ge=1, le=10**9)] = 10
    """Copy the online network to the target network every this many gradient steps (paper Table 5)."""
    hidden: Annotated[int, Field(ge=1, le=4096)] = 64
    """Width of the three hidden layers (ours: chosen by measurement, see docs/design.md)."""
    dropout: Annotated[float, Field(ge=0.0, lt=1.0)] = 0.1  # 1 would scale the kept units by 1 / 0
    """Dropout between hidden layers during updates; off when acting and for targets."""
    learning_rate: Annotated[float, Field(gt=0.0, lt=1.0)] = 3e-3
    """Adam learning rate (ours: chosen by measurement, see docs/design.md)."""
    batch_size: Annotated[int, Field(ge=1, le=65_536)] = 32
    """Minibatch size of each gradient step (ours: SB3 DQN's default; see docs/design.md)."""
    replay_size: Annotated[int, Field(ge=1, le=MAX_REPLAY_SIZE)] = 50_000
    """Replay buffer capacity in transitions (ours)."""
    learning_starts: Annotated[int, Field(ge=0, le=10**9)] = 64
    """Transitions stored before the first gradient step."""
    local_view: int = ENV_DEFAULTS.local_view
    """Side of the ``local`` observation's egocentric windows (odd, 3..21; beyond the paper)."""
    obstacle_reach: bool = ENV_DEFAULTS.obstacle_reach
    """Beyond the paper, ``local`` observation only: the obstacles' window also marks (at 0.5)
    the cells an obstacle may enter on its next move, what ``astar-replan`` plans around."""
    progress_reward: bool = False
    """Shaped reward only: pay ``closer`` x the distance gained instead of a fixed +10 per
    closer move (potential-based shaping; beyond the paper, see ``RewardConfig.progress_reward``)."""
    obstacle_penalty: Annotated[float, Field(ge=-1000.0, le=0.0)] = RewardConfig.obstacle_penalty
    """Shaped reward only: the term for a move that lowers the distance to the nearest obstacle
    (paper Eq. 1: -20). 0 leaves obstacle avoidance to the collision penalty alone."""
    action_mask: bool = False
    """Beyond the paper: argmax Q runs only over the moves the static maze allows from the
    agent's cell (the env's ``info["action_mask"]``: grid edge, walls, corner rule against
    walls), in acting, in testing and in the online argmax of the Double DQN target. Random
    and A* actions are unchanged. Works with both observations."""
    mask_obstacles: bool = ENV_DEFAULTS.mask_obstacles
    """Beyond the paper, with ``action_mask``: the move mask also rules out a move onto an
    obstacle or into a cell one may enter next (while any other move is left)."""
    mask_patience: int = ENV_DEFAULTS.mask_patience
    """Beyond the paper, with ``mask_obstacles``: on a cell the agent has been on this many times
    this episode the mask lets it move near an obstacle again (0: never): it takes the risk
    rather than pace to the step limit (``EnvOptions.mask_patience``)."""
    mask_risk: str = ENV_DEFAULTS.mask_risk
    """Beyond the paper, with ``mask_obstacles``: what the mask keeps when it lets go of the
    obstacles' reach: 'any' move, 'reach' (never onto an obstacle's own cell), 'reach-shortest'
    or 'reach-fresh' (and out of patience only the shortest-path or least-visited moves;
    ``EnvOptions.mask_risk``)."""
    mask_corner_stay: bool = ENV_DEFAULTS.mask_corner_stay
    """Beyond the paper, with ``mask_obstacles``: a diagonal an obstacle blocks at its corner
    keeps the agent in place, so the mask rules it out when an obstacle may step onto the
    agent's own cell (``EnvOptions.mask_corner_stay``)."""
    visit_cap: int = ENV_DEFAULTS.visit_cap
    """Beyond the paper, ``local`` observation only: the visit window shows count / visit_cap,
    capped at 1 (default 3: a cell visited 3 times and one visited 50 times look the same)."""
    carry_target: bool = True
    """Sequential protocol (paper Section 4.1; ``train --init-from RUN``, a study's
    ``protocol: sequential``): the run starts from the previous maze's online weights always,
    and with this also from its target network (else the target starts as a copy of the
    online weights). The paper keeps one agent object across mazes, so it carries everything."""
    carry_optimizer: bool = True
    """Sequential protocol: continue the previous run's Adam moments and step count (else a
    fresh Adam); for PPO / A2C, the SB3 model's optimizer."""
    carry_replay: bool = True
    """Sequential protocol: start with the previous run's replay memory (else an empty one)."""

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        """Raise ``AgentError`` on an impossible or unsafe setting, naming the limit."""
        algorithm(self.algo)  # an unknown one is refused first, naming the known ones
        checked(SETTINGS, {f.name: getattr(self, f.name) for f in fields(self)}, _refusal)
        try:
            self.env()
        except ValueError as exc:  # the env's options check their own settings
            raise AgentError(str(exc)) from None
        self._check_combinations()

    def _check_combinations(self) -> None:
        """The settings that depend on one another: the move mask, the replay memory's size,
        the DDQN family's own settings, the reward's terms."""
        if self.mask_obstacles and not self.action_mask:
            raise AgentError("mask_obstacles narrows the move mask; set action_mask too")
        replay_bytes = self.replay_size * replay_bytes_per_transition(self)
        if replay_bytes > MAX_REPLAY_BYTES:
            raise AgentError(
                f"replay_size {self.replay_size} at this observation ({replay_bytes_per_transition(self)} bytes a transition) "
                f"is {replay_bytes / 1e9:.1f} GB; the limit is {MAX_REPLAY_BYTES / 1e9:.1f} GB a run"
            )
        changed = [name for name in DDQN_ONLY if getattr(self, name) != DEFAULTS[name]]
        if changed and algorithm(self.algo).family == "sb3":
            raise AgentError(
                f"{', '.join(DDQN_ONLY[:-1])} and {DDQN_ONLY[-1]} are settings of the DDQN family; {self.algo} uses the defaults"
            )
        for name in ("progress_reward", "obstacle_penalty"):
            if name in changed and self.reward != "shaped":
                raise AgentError(f"{name} changes the shaped reward; this run uses the standard reward")

    @classmethod
    def for_algo(cls, algo: str, **overrides: Any) -> "AgentConfig":
        """The defaults of ``algo`` (``agents.learning.algorithms``) with ``overrides`` applied."""
        entry = algorithm(algo)
        return cls.from_dict(
            {"algo": algo, "reward": entry.reward, "guidance_p": entry.guidance_p, **overrides}
        )

    @classmethod
    def from_dict(cls, data: Any, source: str | None = None) -> "AgentConfig":
        """Build from plain data (a number for a float setting becomes a float); unknown keys and
        wrong types raise ``AgentError``, prefixed with ``source`` (e.g. the ``run.yaml``) when given."""
        try:
            if not isinstance(data, dict):
                raise AgentError("must be a mapping of settings")
            return cls(**dict(checked(SETTINGS, upgrade_settings(data), _refusal)))
        except AgentError as exc:
            raise (AgentError(f"{source}: {exc}") if source else exc) from None

    @classmethod
    def from_yaml(
        cls, path: str | Path, under: dict[str, Any] | None = None, **overrides: Any
    ) -> "AgentConfig":
        """Load a YAML settings file (``infra.yamlsafe.read_yaml``); the algorithm's defaults apply first, then
        ``under`` (a named preset's settings), then the file, then ``overrides``."""
        try:
            data = read_yaml(path, MAX_CONFIG_BYTES, "a settings file").data or {}
        except YamlFileError as exc:
            raise AgentError(str(exc)) from None
        if not isinstance(data, dict) or not all(isinstance(k, str) for k in data):  # `1: 2` was a TypeError
            raise AgentError(f"{path}: must be a mapping of settings")
        # the file's own keys and values first (those not overridden), so that their refusal names the file
        own = upgrade_settings({k: v for k, v in data.items() if k not in overrides})
        checked(SETTINGS, own, lambda problem: AgentError(f"{path}: {_refusal(problem)}"))
        data = {**(under or {}), **data, **overrides}
        return cls.for_algo(data.pop("algo", DEFAULT_ALGO), **data)

    def env(self) -> EnvOptions:
        """The options of every env this run trains, tests and is evaluated in: each
        ``EnvOptions`` field is the setting of the same name (the reward's coefficients aside,
        which two reward settings make), so a new env option needs only its field here."""
        shared = {f.name: getattr(self, f.name) for f in fields(EnvOptions) if f.name != "reward_config"}
        reward_config = RewardConfig(
            progress_reward=self.progress_reward, obstacle_penalty=float(self.obstacle_penalty)
        )
        return EnvOptions(**shared, reward_config=reward_config)

    def env_options(self) -> dict[str, Any]:
        """:meth:`env` as ``MazeEnv`` / ``evaluate`` keyword arguments, reward aside (for a call
        that sets the reward itself)."""
        options = self.env()
        return {f.name: getattr(options, f.name) for f in fields(options) if f.name != "reward"}

    def to_dict(self) -> dict[str, Any]:
        """Plain data, for ``run.yaml``."""
        return dataclasses.asdict(self)

    def identity(self) -> dict[str, Any]:
        """:func:`settings_identity` of this config: what a recorded run must match."""
        return settings_identity(self.to_dict())

    def replace(self, **changes: Any) -> "AgentConfig":
        """A copy with ``changes`` applied (validated)."""
        return dataclasses.replace(self, **changes)


def _settings_schema() -> type[BaseModel]:
    """``AgentConfig``'s fields as a pydantic model: each field's type and range, strictly (no
    text for a number, no 1 for true) and no unknown key. The algorithm and the env's settings
    are left to the registry and to ``EnvOptions``, which check them."""
    hints = get_type_hints(AgentConfig, include_extras=True)
    elsewhere = {"algo"} | {f.name for f in fields(EnvOptions)}
    return create_model(
        "AgentSettings",
        __config__=ConfigDict(strict=True, extra="forbid"),
        **{f.name: (Any if f.name in elsewhere else hints[f.name], f.default) for f in fields(AgentConfig)},
    )


SETTINGS = _settings_schema()
#: every setting's default, and those only the DDQN family may change
DEFAULTS = {f.name: f.default for f in fields(AgentConfig)}
DDQN_ONLY = ("action_mask", "local_view", "progress_reward", "obstacle_penalty")


def _refusal(problem: Problem) -> AgentError:
    """A settings problem as one line: ``hidden must be an integer in [1, 4096], got 0``."""
    name = problem.loc[0] if problem.loc else ""
    if problem.kind == "extra_forbidden":
        return AgentError(f"unknown setting {name!r}; known settings are {', '.join(SETTINGS.model_fields)}")
    return AgentError(f"{name} must be {allowed(SETTINGS.model_fields[name])}, got {problem.value!r}")


def upgrade_settings(data: dict[str, Any]) -> dict[str, Any]:
    """Settings saved by older versions, in today's names.

    ``corner_rule`` (what a corner-blocked diagonal did; walls always ended the episode) is now
    ``blocked_move`` for every blocked move: ``collide`` is exactly the old behaviour, the old
    ``stay`` becomes ``stay`` for walls and the grid edge too. ``shield`` (the local agent's
    argmax over the visibly free moves) is now ``action_mask``, from the static maze.
    """
    data = dict(data)
    if "corner_rule" in data:
        old = data.pop("corner_rule")
        data.setdefault("blocked_move", old)
    if "shield" in data:
        old = data.pop("shield")
        data.setdefault("action_mask", old)
    return data


def replay_bytes_per_transition(config: AgentConfig, shape: tuple[int, int] | None = None) -> int:
    """Bytes one replay transition takes: one float32 record of obs and next obs, action,
    reward, terminated and the next cell's 8-move action mask (``agents.learning.replay``);
    ``onehot`` needs the maze ``shape`` (without it, its upper bound)."""
    return (2 * observation_size(config.obs, config.local_view, shape) + 3 + 8) * 4


def parse_overrides(pairs: list[str]) -> dict[str, Any]:
    """``["lr=0.001", "hidden=64"]`` -> typed values (YAML scalars)."""
    out = {}
    for pair in pairs:
        if "=" not in pair:
            raise AgentError(f"--set {pair!r}: use KEY=VALUE, e.g. --set hidden=64")
        key, value = pair.split("=", 1)
        try:
            out[key.strip()] = safe_load(value)
        except yaml.YAMLError as exc:  # `--set hidden=[` was a traceback
            raise AgentError(
                f"--set {pair!r}: the value is not valid YAML ({str(exc).splitlines()[0]}); quote text values"
            ) from None
    return out
