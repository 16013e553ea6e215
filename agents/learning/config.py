"""Agent settings as one dataclass, loaded from YAML with unknown keys rejected.

Each algorithm's defaults (its reward and A* p) come from ``agents.learning.algorithms``.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import yaml

from agents.errors import AgentError
from agents.learning.algorithms import DEFAULT_ALGO, algorithm
from infra.yamlsafe import YamlFileError, read_yaml, safe_load
from sim.env import (
    BLOCKED_MOVES,
    ENV_DEFAULTS,
    LOCAL_WINDOW,
    VISIT_CAP,
    EnvOptions,
    RewardConfig,
    check_local_view,
    check_visit_cap,
    observation_size,
)

#: Replay memory per run is refused above this many transitions (about 1.3 GB at 78-float local obs).
MAX_REPLAY_SIZE = 2_000_000
#: ... and above this many bytes, whatever the observation size (a 21x21 local view is 1326 floats).
MAX_REPLAY_BYTES = 1_500_000_000
#: Settings added after runs were first recorded, with the value every earlier run had. At that
#: value a setting is left out of a run's identity (its fingerprint, a study's "already finished"
#: check), so the runs, studies and checkpoints made before it existed still match their config.
#: Where DDQNA's guided action comes from (``guidance_planner``).
GUIDANCE_PLANNERS = ("static", "replan")
LATER_SETTINGS: dict[str, Any] = {
    "obstacle_reach": False,
    "mask_obstacles": False,
    "guidance_planner": "static",
    "visit_cap": VISIT_CAP,
}


def settings_identity(settings: dict[str, Any]) -> dict[str, Any]:
    """``settings`` (a config as plain data, e.g. ``run.yaml``'s) without the ``LATER_SETTINGS``
    at their earlier value: what two configs must share to be the same run."""
    return {k: v for k, v in settings.items() if not (k in LATER_SETTINGS and v == LATER_SETTINGS[k])}


MAX_EPISODES = 1_000_000
MAX_CONFIG_BYTES = 1 << 20
MAX_STEPS_LIMIT = 100_000


@dataclass
class AgentConfig:
    """Everything that defines a training run besides the maze and the seed."""

    algo: str = DEFAULT_ALGO
    """Algorithm id, one of ``agents.learning.algorithms.ALGORITHMS``."""
    reward: str = ENV_DEFAULTS.reward
    """Reward of the env: 'shaped' (paper Eq. 1) or 'standard' (-1 a step)."""
    guidance_p: float = 0.5
    """Probability of taking the A* action when not exploring (paper Eq. 5 p); 0 = no A*."""
    guidance_decay: float = 1.0
    """p is multiplied by this after every episode (1.0: the paper's constant p; beyond the
    paper, < 1 hands the agent its own mistakes as training goes on)."""
    guidance_planner: str = "static"
    """Where the guided action (probability p) comes from: 'static', the paper's A* on the
    walls (blind to the obstacles); beyond the paper, 'replan', ``astar-replan``'s move, planned
    every step around the obstacles' current and possible next cells."""
    obs: str = ENV_DEFAULTS.obs
    """Observation: 'position' (the paper's row/col), 'local' (goal vector and 5x5 windows) or,
    beyond the paper, 'onehot' (the agent's cell as a one-hot vector: no Q carried over
    between neighbouring cells; a policy is tied to one maze, like 'position')."""
    episodes: int = 2000
    """Training episodes per maze (paper Table 5)."""
    max_steps: int = ENV_DEFAULTS.max_steps
    """Step limit of an episode (paper Table 5)."""
    blocked_move: str = ENV_DEFAULTS.blocked_move
    """What a blocked move (grid edge, wall, corner rule) does: 'stay' keeps the agent in
    place and the episode goes on (the paper's tables), 'collide' ends it (docs/algorithm.md, section 1)."""
    epsilon_start: float = 1.0
    """Initial exploration rate (paper Table 5)."""
    epsilon_end: float = 0.01
    """Lowest exploration rate (paper Table 5)."""
    epsilon_decay: float = 0.9977
    """Epsilon is multiplied by this after every episode (paper Table 5, Eq. 3)."""
    gamma: float = 0.99
    """Discount factor (paper Table 5)."""
    target_update_every: int = 10
    """Copy the online network to the target network every this many gradient steps (paper Table 5)."""
    hidden: int = 64
    """Width of the three hidden layers (ours: chosen by measurement, see docs/design.md)."""
    dropout: float = 0.1
    """Dropout between hidden layers during updates; off when acting and for targets."""
    learning_rate: float = 3e-3
    """Adam learning rate (ours: chosen by measurement, see docs/design.md)."""
    batch_size: int = 32
    """Minibatch size of each gradient step (ours: SB3 DQN's default; see docs/design.md)."""
    replay_size: int = 50_000
    """Replay buffer capacity in transitions (ours)."""
    learning_starts: int = 64
    """Transitions stored before the first gradient step."""
    local_view: int = LOCAL_WINDOW
    """Side of the ``local`` observation's egocentric windows (odd, 3..21; beyond the paper)."""
    obstacle_reach: bool = False
    """Beyond the paper, ``local`` observation only: the obstacles' window also marks (at 0.5)
    the cells an obstacle may enter on its next move, what ``astar-replan`` plans around."""
    progress_reward: bool = False
    """Shaped reward only: pay ``closer`` x the distance gained instead of a fixed +10 per
    closer move (potential-based shaping; beyond the paper, see ``RewardConfig.progress_reward``)."""
    obstacle_penalty: float = -20.0
    """Shaped reward only: the term for a move that lowers the distance to the nearest obstacle
    (paper Eq. 1: -20). 0 leaves obstacle avoidance to the collision penalty alone."""
    action_mask: bool = False
    """Beyond the paper: argmax Q runs only over the moves the static maze allows from the
    agent's cell (the env's ``info["action_mask"]``: grid edge, walls, corner rule against
    walls), in acting, in testing and in the online argmax of the Double DQN target. Random
    and A* actions are unchanged. Works with both observations."""
    mask_obstacles: bool = False
    """Beyond the paper, with ``action_mask``: the move mask also rules out a move onto an
    obstacle or into a cell one may enter next (while any other move is left)."""
    visit_cap: int = VISIT_CAP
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
        if self.reward not in ("shaped", "standard"):
            raise AgentError(f"reward must be 'shaped' or 'standard', got {self.reward!r}")
        if self.obs not in ("position", "local", "onehot"):
            raise AgentError(f"obs must be 'position', 'local' or 'onehot', got {self.obs!r}")
        if self.blocked_move not in BLOCKED_MOVES:
            raise AgentError(f"blocked_move must be 'stay' or 'collide', got {self.blocked_move!r}")
        if not 0.0 <= self.guidance_p <= 1.0:
            raise AgentError(f"guidance_p must be in [0, 1], got {self.guidance_p}")
        if self.guidance_planner not in GUIDANCE_PLANNERS:
            raise AgentError(
                f"guidance_planner must be one of {', '.join(GUIDANCE_PLANNERS)}, got {self.guidance_planner!r}"
            )
        for name, low, high in (
            ("episodes", 1, MAX_EPISODES),
            ("max_steps", 1, MAX_STEPS_LIMIT),
            ("replay_size", 1, MAX_REPLAY_SIZE),
            ("hidden", 1, 4096),
            ("batch_size", 1, 65_536),
            ("target_update_every", 1, 10**9),
            ("learning_starts", 0, 10**9),
        ):
            value = getattr(self, name)
            if not isinstance(value, int) or isinstance(value, bool) or not low <= value <= high:
                raise AgentError(f"{name} must be an integer in [{low}, {high}], got {value!r}")
        for name in ("epsilon_start", "epsilon_end", "epsilon_decay", "gamma", "dropout", "guidance_decay"):
            value = getattr(self, name)
            # dropout 1 drops every unit, and the kept ones' scale 1 / (1 - p) divides by zero
            below_one = name == "dropout"
            if (
                not isinstance(value, (int, float))
                or isinstance(value, bool)
                or not (0.0 <= value < 1.0 if below_one else 0.0 <= value <= 1.0)
            ):
                raise AgentError(
                    f"{name} must be a number in [0, {'1)' if below_one else '1]'}, got {value!r}"
                )
        self._check_combinations()

    def _check_local_settings(self) -> None:
        """The settings of the ``local`` observation: valid, and left at their defaults under
        any other observation."""
        try:
            check_local_view(self.local_view)
            check_visit_cap(self.visit_cap)
        except ValueError as exc:
            raise AgentError(str(exc)) from None
        for name, changed, what in (
            ("local_view", self.local_view != LOCAL_WINDOW, "sets the local observation's windows"),
            ("obstacle_reach", self.obstacle_reach, "marks cells in the local observation"),
            ("visit_cap", self.visit_cap != VISIT_CAP, "sets the local observation's visit window"),
        ):
            if changed and self.obs != "local":
                raise AgentError(f"{name} {what}; this run uses obs {self.obs!r}")

    def _check_combinations(self) -> None:
        """The settings that depend on one another: the observation, the replay memory's size,
        the DDQN family's own settings, the reward's terms."""
        self._check_local_settings()
        if self.mask_obstacles and not self.action_mask:
            raise AgentError("mask_obstacles narrows the move mask; set action_mask too")
        replay_bytes = self.replay_size * replay_bytes_per_transition(self)
        if replay_bytes > MAX_REPLAY_BYTES:
            raise AgentError(
                f"replay_size {self.replay_size} at this observation ({replay_bytes_per_transition(self)} bytes a transition) "
                f"is {replay_bytes / 1e9:.1f} GB; the limit is {MAX_REPLAY_BYTES / 1e9:.1f} GB a run"
            )
        for name in ("action_mask", "mask_obstacles", "carry_target", "carry_optimizer", "carry_replay"):
            if not isinstance(getattr(self, name), bool):
                raise AgentError(f"{name} must be true or false, got {getattr(self, name)!r}")
        if algorithm(self.algo).family == "sb3" and (
            self.action_mask
            or self.local_view != LOCAL_WINDOW
            or self.progress_reward
            or self.obstacle_penalty != -20.0
        ):
            raise AgentError(
                f"action_mask, local_view, progress_reward and obstacle_penalty are settings of the DDQN family; {self.algo} uses the defaults"
            )
        if not isinstance(self.progress_reward, bool):
            raise AgentError(f"progress_reward must be true or false, got {self.progress_reward!r}")
        if self.progress_reward and self.reward != "shaped":
            raise AgentError("progress_reward changes the shaped reward; this run uses the standard reward")
        if not isinstance(self.obstacle_penalty, (int, float)) or not -1000.0 <= self.obstacle_penalty <= 0.0:
            raise AgentError(
                f"obstacle_penalty must be a number in [-1000, 0], got {self.obstacle_penalty!r}"
            )
        if self.obstacle_penalty != -20.0 and self.reward != "shaped":
            raise AgentError(
                "obstacle_penalty is a term of the shaped reward; this run uses the standard reward"
            )
        if not isinstance(self.learning_rate, (int, float)) or not 0 < self.learning_rate < 1:
            raise AgentError(f"learning_rate must be in (0, 1), got {self.learning_rate!r}")

    @classmethod
    def for_algo(cls, algo: str, **overrides: Any) -> "AgentConfig":
        """The defaults of ``algo`` (``agents.learning.algorithms``) with ``overrides`` applied."""
        entry = algorithm(algo)
        return cls.from_dict(
            {"algo": algo, "reward": entry.reward, "guidance_p": entry.guidance_p, **overrides}
        )

    @classmethod
    def from_dict(cls, data: Any, source: str = "config") -> "AgentConfig":
        """Build from plain data; unknown keys and wrong types raise ``AgentError``."""
        if not isinstance(data, dict):
            raise AgentError(f"{source}: must be a mapping of settings")
        data = upgrade_settings(data)
        known = {f.name: f for f in fields(cls)}
        unknown = [k for k in data if k not in known]
        if unknown:
            raise AgentError(
                f"{source}: unknown setting {unknown[0]!r}; known settings are {', '.join(known)}"
            )
        clean = {}
        for key, value in data.items():
            default = known[key].default
            if isinstance(default, float) and isinstance(value, int) and not isinstance(value, bool):
                value = float(value)
            if type(default) is not type(value):
                raise AgentError(f"{source}: setting {key!r} must be {type(default).__name__}, got {value!r}")
            clean[key] = value
        return cls(**clean)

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
        data = {**(under or {}), **data, **overrides}
        return cls.for_algo(data.pop("algo", DEFAULT_ALGO), **data)

    def env(self) -> EnvOptions:
        """The options of every env this run trains, tests and is evaluated in."""
        return EnvOptions(
            reward=self.reward,
            obs=self.obs,
            max_steps=self.max_steps,
            blocked_move=self.blocked_move,
            reward_config=RewardConfig(
                progress_reward=self.progress_reward, obstacle_penalty=float(self.obstacle_penalty)
            ),
            local_view=self.local_view,
            obstacle_reach=self.obstacle_reach,
            mask_obstacles=self.mask_obstacles,
            visit_cap=self.visit_cap,
        )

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
