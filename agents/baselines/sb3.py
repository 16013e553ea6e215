"""The ``ppo`` and ``a2c`` baselines: stable-baselines3 on ``MazeEnv`` (docs/algorithm.md, section 7).

Both use SB3's default hyperparameters and ``MlpPolicy`` on the ``standard`` reward with the
``position`` observation (the paper's setup), on SB3 vectorised envs (``DummyVecEnv``), and
stop after a number of training *episodes* (not timesteps) so they get the same budget as
the DDQN runs. They are tested with the deterministic policy through
:func:`agents.evaluate.evaluate` (wrap the model in :class:`Sb3Policy`).

Weights are saved as the policy's ``state_dict`` tensors only and loaded with
``torch.load(..., weights_only=True)``: a weights file can never run code when it is read.
"""

from __future__ import annotations

import contextlib
import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np
import torch
from stable_baselines3 import A2C, PPO
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import DummyVecEnv

from agents.errors import AgentError
from infra.fileio import open_input
from infra.tensorfile import load_tensors, load_weights, save_tensors
from sim.env import ENV_DEFAULTS, EnvOptions, MazeEnv, visited_pct
from sim.maze import Maze

ALGOS: dict[str, type[BaseAlgorithm]] = {"ppo": PPO, "a2c": A2C}

#: n_envs used when ``train_sb3`` is not told. A2C: 8 (SB3's defaults otherwise), the
#: fastest measured. PPO: 8 envs of ``n_steps`` 256 each, so that a rollout is still SB3's
#: default 2048 transitions and a run makes as many PPO updates as with one env, while the
#: policy's forward pass serves 8 envs at once (about 1.9x the env steps per CPU second on
#: env-01; see docs/design.md, "Baselines", for the effect on results).
DEFAULT_N_ENVS: dict[str, int] = {"ppo": 8, "a2c": 8}
#: SB3's default rollout length of one PPO update, in transitions over all envs.
PPO_ROLLOUT = 2048


class BaselineError(AgentError):
    """A baseline cannot be built or loaded (unknown algorithm, bad weights file...)."""


@dataclass
class Sb3Result:
    """What one SB3 training run produced."""

    algo: str
    model: BaseAlgorithm
    seed: int
    n_envs: int
    #: one dict per training episode: episode, steps, reward, reason, visited_pct, seconds
    episodes: list[dict[str, Any]] = field(default_factory=list)
    env_steps: int = 0
    updates: int = 0
    wall_seconds: float = 0.0

    @property
    def steps_per_second(self) -> float:
        """Env steps per wall-clock second over the whole run."""
        return self.env_steps / self.wall_seconds if self.wall_seconds > 0 else 0.0


class EpisodeLimitCallback(BaseCallback):
    """Stops SB3 training once ``episodes`` training episodes have ended, recording each one.

    Episode ends are counted from the vectorised env's ``dones`` after every vector step, in
    env-index order. Training stops at the first vector step where the count reaches
    ``episodes``; exactly ``episodes`` records are kept. With ``n_envs > 1``, up to
    ``n_envs - 1`` other envs may finish an episode on that same final vector step: those
    surplus episodes are neither recorded nor counted. The partial rollout collected when
    the limit is hit is not trained on (SB3 ends ``learn`` when a callback returns False).
    """

    def __init__(self, episodes: int, maze: Maze, progress: Callable[[dict[str, Any]], None] | None = None):
        super().__init__(verbose=0)
        self.limit = int(episodes)
        self.maze = maze
        self.progress = progress
        self.records: list[dict[str, Any]] = []
        self._returns: np.ndarray | None = None
        self._starts: list[float] = []

    def _on_training_start(self) -> None:
        n = self.training_env.num_envs
        self._returns = np.zeros(n, dtype=np.float64)
        self._starts = [time.perf_counter()] * n

    def _on_step(self) -> bool:
        rewards = self.locals["rewards"]
        dones = self.locals["dones"]
        infos = self.locals["infos"]
        self._returns += rewards
        for i in np.flatnonzero(dones):
            now = time.perf_counter()
            if len(self.records) < self.limit:
                info = infos[i]
                record = {
                    "episode": len(self.records) + 1,
                    "steps": int(info["steps"]),
                    "reward": float(self._returns[i]),
                    "reason": info["reason"],
                    "visited_pct": visited_pct(int(info["visited"]), self.maze),
                    "seconds": now - self._starts[i],
                }
                self.records.append(record)
                if self.progress is not None:
                    self.progress(record)
            self._returns[i] = 0.0
            self._starts[i] = now
        return len(self.records) < self.limit


@contextlib.contextmanager
def torch_threads(n: int | None):
    """Run the block with ``torch.set_num_threads(n)`` and restore the old count after.

    SB3's networks are tiny, so intra-op threads only add synchronisation: measured on this
    2-core machine under load, PPO with 2 threads was 16x slower than with 1 (38 s vs 2.4 s
    for the same 2074 env steps and 10 updates). ``None`` leaves the setting alone.
    """
    if n is None:
        yield
        return
    old = torch.get_num_threads()
    torch.set_num_threads(int(n))
    try:
        yield
    finally:
        torch.set_num_threads(old)


def _check_algo(algo: str) -> type[BaseAlgorithm]:
    try:
        return ALGOS[algo]
    except KeyError:
        raise BaselineError(f"unknown baseline {algo!r}; choose one of {', '.join(ALGOS)}") from None


def make_vec_env(
    maze: Maze, n_envs: int, *, options: EnvOptions = ENV_DEFAULTS, **settings: Any
) -> DummyVecEnv:
    """``n_envs`` copies of ``MazeEnv`` with ``options`` (and ``settings`` on top), in one
    ``DummyVecEnv``; the baselines always learn the standard reward."""
    options = options.with_(**settings).with_(reward="standard")

    def make() -> MazeEnv:
        return MazeEnv(maze, options=options)

    return DummyVecEnv([make for _ in range(n_envs)])


def make_model(algo: str, env: DummyVecEnv, seed: int) -> BaseAlgorithm:
    """An SB3 ``algo`` model with default hyperparameters and ``MlpPolicy`` on CPU; PPO's
    ``n_steps`` is cut so that one rollout over all envs stays SB3's default 2048 transitions."""
    cls = _check_algo(algo)
    extra = {"n_steps": max(1, PPO_ROLLOUT // env.num_envs)} if cls is PPO else {}
    return cls("MlpPolicy", env, seed=int(seed), device="cpu", verbose=0, **extra)


def train_sb3(
    algo: str,
    maze: Maze,
    *,
    episodes: int,
    seed: int,
    options: EnvOptions = ENV_DEFAULTS,
    n_envs: int | None = None,
    progress: Callable[[dict[str, Any]], None] | None = None,
    threads: int | None = 1,
    start: dict[str, Any] | None = None,
    carry_optimizer: bool = True,
    **settings: Any,
) -> Sb3Result:
    """Train ``ppo`` or ``a2c`` on ``maze`` for exactly ``episodes`` recorded training episodes.

    Deterministic for a given ``seed`` and ``n_envs`` (SB3 seeds Python, NumPy, torch and
    env ``i`` with ``seed + i``). ``progress(record)`` is called after every recorded
    episode. See :class:`EpisodeLimitCallback` for how the episode count is enforced.
    ``threads`` is the torch thread count while training (see :func:`torch_threads`). The envs
    are built from ``options`` with ``settings`` (``max_steps``, ``obs``, ...) on top.
    """
    _check_algo(algo)
    options = options.with_(**settings)
    max_steps = options.max_steps
    if not isinstance(episodes, int) or isinstance(episodes, bool) or episodes < 1:
        raise BaselineError(f"episodes must be a positive integer, got {episodes!r}")
    n_envs = int(n_envs or DEFAULT_N_ENVS[algo])
    if n_envs < 1:
        raise BaselineError(f"n_envs must be at least 1, got {n_envs}")
    env = make_vec_env(maze, n_envs, options=options)
    model = make_model(algo, env, seed)
    if start is not None:  # the sequential protocol: the previous maze's model goes on
        continue_model(model, start, carry_optimizer=carry_optimizer)
    callback = EpisodeLimitCallback(episodes, maze, progress)
    # Every episode ends within max_steps, so this budget is never the limit; the callback is.
    budget = episodes * max_steps + n_envs * getattr(model, "n_steps", 1) * 2
    with torch_threads(threads):
        start = time.perf_counter()
        model.learn(total_timesteps=budget, callback=callback, progress_bar=False)
        wall = time.perf_counter() - start
    return Sb3Result(
        algo=algo,
        model=model,
        seed=int(seed),
        n_envs=n_envs,
        episodes=callback.records,
        env_steps=int(model.num_timesteps),
        updates=int(getattr(model, "_n_updates", 0)),
        wall_seconds=wall,
    )


class Sb3Policy:
    """An SB3 model as a test :class:`agents.runs.evaluate.Policy`.

    ``deterministic`` (docs/algorithm.md, section 7): the most likely action. Otherwise an action sampled
    from the policy's distribution, as SB3's own ``model.predict(obs)`` does by default
    (``deterministic=False``), but drawn from a generator seeded with ``seed`` so a test is
    repeatable.
    """

    def __init__(self, model: BaseAlgorithm, *, deterministic: bool = True, seed: int = 0):
        self.model = model
        self.model.policy.set_training_mode(False)
        self.deterministic = deterministic
        self.test_mode = "greedy" if deterministic else "sampled"
        """What ``test.json`` records as the test's ``mode``."""
        self.rng = np.random.default_rng([int(seed), 5])

    def reset(self, env: MazeEnv) -> None:
        """Nothing to reset: the policy is memoryless (the sampling generator runs on)."""

    def act(self, obs: np.ndarray, env: MazeEnv) -> int:
        """The policy's action for ``obs``: its mode, or a sample."""
        with torch.no_grad():
            tensor = torch.as_tensor(np.asarray(obs, dtype=np.float32)[None])
            probs = (
                self.model.policy.get_distribution(tensor).distribution.probs[0].numpy().astype(np.float64)
            )
        if self.deterministic:
            return int(probs.argmax())
        return int(self.rng.choice(len(probs), p=probs / probs.sum()))


def policy_state(model: BaseAlgorithm) -> dict[str, torch.Tensor]:
    """The policy's parameters and buffers as a plain ``{name: tensor}`` dict (CPU copies)."""
    return {name: tensor.detach().cpu().clone() for name, tensor in model.policy.state_dict().items()}


SB3_CARRY_FORMAT = "ddqna-sb3-carry/1"


def continue_model(model: BaseAlgorithm, start: dict[str, Any], *, carry_optimizer: bool = True) -> None:
    """Give a fresh ``model`` the policy (and, with ``carry_optimizer``, the optimizer state) of
    ``start`` (``load_sb3_carry`` output): the previous maze's model goes on training."""
    policy = start.get("policy")
    expected = model.policy.state_dict()
    if (
        not isinstance(policy, dict)
        or set(policy) != set(expected)
        or any(policy[k].shape != expected[k].shape for k in expected)
    ):
        raise BaselineError(
            f"{start.get('source', 'the carried model')}: its policy does not fit this network"
        )
    model.policy.load_state_dict(policy)
    if carry_optimizer and start.get("optimizer") is not None:
        try:
            model.policy.optimizer.load_state_dict(start["optimizer"])
        except (ValueError, KeyError, TypeError) as exc:
            raise BaselineError(
                f"{start.get('source', 'the carried model')}: its optimizer state does not fit ({exc})"
            ) from None


def save_sb3_carry(folder: str | os.PathLike, model: BaseAlgorithm) -> None:
    """Write ``folder/carry.pt``: the policy's tensors and its optimizer's state (plain data and tensors)."""
    data = {
        "format": SB3_CARRY_FORMAT,
        "policy": policy_state(model),
        "optimizer": model.policy.optimizer.state_dict(),
    }
    save_tensors(Path(folder) / "carry.pt", data)


def load_sb3_carry(folder: str | os.PathLike) -> dict[str, Any]:
    """What an SB3 run folder hands on: its ``carry.pt``, else its ``model.pt`` (policy only)."""
    folder = Path(folder)
    path = folder / "carry.pt"
    if not path.exists():
        return {"source": folder.name, "policy": load_weights(folder / "model.pt"), "optimizer": None}
    try:
        with open_input(path) as handle:
            data = load_tensors(handle)
    except OSError as exc:
        raise BaselineError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    except Exception as exc:
        first = str(exc).splitlines()[0][:120] if str(exc) else type(exc).__name__
        raise BaselineError(f"{path}: damaged or not a carry file ({first})") from None
    if not isinstance(data, dict) or data.get("format") != SB3_CARRY_FORMAT:
        raise BaselineError(f"{path}: not a PPO / A2C carry file")
    return {"source": folder.name, "policy": data.get("policy"), "optimizer": data.get("optimizer")}


def load_sb3_policy(
    algo: str,
    maze: Maze,
    path: str | os.PathLike,
    *,
    options: EnvOptions = ENV_DEFAULTS,
    deterministic: bool = True,
    seed: int = 0,
    **settings: Any,
) -> Sb3Policy:
    """Rebuild an ``algo`` model for ``maze`` and load ``path`` with ``weights_only=True``
    (``deterministic`` and ``seed``: as :class:`Sb3Policy`).

    Raises :class:`BaselineError` (one line naming the file) when the file cannot be read,
    holds anything but tensors, or does not fit the network.
    """
    options = options.with_(**settings)
    obs = options.obs
    model = make_model(algo, make_vec_env(maze, 1, options=options), seed=0)
    try:
        state = load_weights(Path(path))
    except AgentError as exc:
        raise BaselineError(str(exc)) from None
    expected = model.policy.state_dict()
    if set(state) != set(expected) or any(state[k].shape != expected[k].shape for k in expected):
        raise BaselineError(
            f"{path}: the weights do not fit the {algo} network for {maze.rows}x{maze.cols} maze {maze.name!r} ({obs} observation)"
        )
    model.policy.load_state_dict(state)
    return Sb3Policy(model, deterministic=deterministic, seed=seed)
