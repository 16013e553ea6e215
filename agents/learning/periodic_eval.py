"""Greedy test episodes every K training episodes: the honest learning curve.

The training goal rate counts episodes steered by ε-random and A* moves, so it can say an
agent has learned when the network alone crashes at step 2. ``PeriodicEvaluator`` runs a few
test episodes (argmax Q, ε = 0, no A*) on its own env with its own seed, from a snapshot of
the weights: training's random draws, and so its results, are bit-identical with evaluation
on or off. The GUI advances an evaluation a few steps a frame (``advance``); the ``train``
command runs each at once (``run``). Both write the rows to ``eval.csv`` beside ``metrics.csv``.
"""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from agents.learning.config import EVAL_EPISODES, EVAL_EVERY, AgentConfig
from agents.learning.policy import QPolicy
from agents.learning.trainer import make_env
from infra.fileio import atomic_write_text
from sim.maze import Maze
from sim.moves import move_target

#: The evaluation env's seed is the run's seed plus this, so its obstacle draws are its own
#: and differ from the final test's (which uses the run's seed).
EVAL_SEED_OFFSET = 100_003
EVAL_FIELDS = ("episode", "test_episodes", "goal_rate", "reward_mean", "steps_mean", "collisions")
EVAL_FILE = "eval.csv"


@dataclass
class _Progress:
    """The evaluation in progress: its policy, which test episode, and the totals so far."""

    episode: int
    policy: QPolicy
    index: int = 0
    obs: np.ndarray | None = None
    reward: float = 0.0
    goals: int = 0
    collisions: int = 0
    total_reward: float = 0.0
    total_steps: int = 0
    endings: list[dict[str, Any]] | None = None


class PeriodicEvaluator:
    """Every ``every`` training episodes, ``episodes`` greedy test episodes on a separate env."""

    def __init__(
        self,
        maze: Maze,
        config: AgentConfig,
        seed: int,
        *,
        every: int = EVAL_EVERY,
        episodes: int = EVAL_EPISODES,
        family: list[Maze] | None = None,
    ):
        """``family``: test episode i runs on ``family[i % len(family)]`` (a multi-maze run)."""
        if every < 1 or episodes < 1:
            raise ValueError("evaluation needs every >= 1 and episodes >= 1")
        self.config = config
        self.every = int(every)
        self.episodes = int(episodes)
        self.seed = int(seed) + EVAL_SEED_OFFSET
        self.mazes = list(family) if family else [maze]
        self.env = make_env(self.mazes[0], config)
        self.rows: list[dict[str, Any]] = []
        self._current: _Progress | None = None

    @property
    def running(self) -> bool:
        """True while an evaluation has test episodes left."""
        return self._current is not None

    def due(self, episodes_done: int) -> bool:
        """True when ``episodes_done`` training episodes call for an evaluation not yet made."""
        if episodes_done <= 0 or episodes_done % self.every:
            return False
        return not (self.rows and self.rows[-1]["episode"] >= episodes_done) and not (
            self._current is not None and self._current.episode == episodes_done
        )

    def start(self, weights, episodes_done: int) -> None:
        """Begin an evaluation of ``weights`` (a tensor dict, copied) after ``episodes_done`` episodes."""
        policy = QPolicy.for_config({k: v.clone() for k, v in weights.items()}, self.config)
        self._current = _Progress(episode=int(episodes_done), policy=policy)
        self._reset_episode()

    def _reset_episode(self) -> None:
        cur = self._current
        maze = self.mazes[cur.index % len(self.mazes)]
        options = {"maze": maze} if len(self.mazes) > 1 else None
        # Every evaluation replays the same obstacle draws, so its points compare like with like.
        seed = self.seed if cur.index == 0 else None
        cur.obs, _ = self.env.reset(seed=seed, options=options)
        cur.reward = 0.0

    def advance(self, max_steps: int) -> dict[str, Any] | None:
        """Step the evaluation in progress by up to ``max_steps`` env steps; its row when it ends."""
        cur = self._current
        if cur is None:
            return None
        for _ in range(max(int(max_steps), 1)):
            action = cur.policy.act(cur.obs, self.env)
            before = self.env.agent
            cur.obs, reward, terminated, truncated, info = self.env.step(action)
            cur.reward += float(reward)
            if terminated or truncated:
                cur.endings = cur.endings or []
                cur.endings.append(ending_of(self.env, info, before, action))
                cur.goals += info["reason"] == "goal"
                cur.collisions += info["reason"] not in ("goal", "max_steps")
                cur.total_reward += cur.reward
                cur.total_steps += int(info["steps"])
                cur.index += 1
                if cur.index >= self.episodes:
                    return self._finish()
                self._reset_episode()
        return None

    def _finish(self) -> dict[str, Any]:
        cur, n = self._current, self.episodes
        row = {
            "episode": cur.episode,
            "test_episodes": n,
            "goal_rate": cur.goals / n,
            "reward_mean": cur.total_reward / n,
            "steps_mean": cur.total_steps / n,
            "collisions": cur.collisions,
            # how each test episode ended (the train view's explanation; not in eval.csv)
            "endings": tuple(cur.endings or ()),
        }
        self.rows.append(row)
        self._current = None
        return row

    def run(self, weights, episodes_done: int) -> dict[str, Any]:
        """A whole evaluation at once (the ``train`` command)."""
        self.start(weights, episodes_done)
        row = None
        while row is None:
            row = self.advance(10_000)
        return row

    def cancel(self) -> None:
        """Drop the evaluation in progress (training restarted)."""
        self._current = None


def ending_of(env, info: dict[str, Any], before, action: int) -> dict[str, Any]:
    """How a test episode ended: its ``reason`` and ``steps``, the agent's ``cell``, and for a
    collision the obstacle's ``motion`` (``patrol``, ``random_walk``...) and the ``cell`` where
    it met the agent (the agent's, or the one it moved into)."""
    ending = {"reason": info["reason"], "steps": int(info["steps"]), "cell": tuple(env.agent), "motion": None}
    if info["reason"] == "dynamic":
        cells = list(env.obstacle_cells)
        for where in (tuple(env.agent), tuple(move_target(before, int(action)))):
            if where in cells:
                ending["cell"], ending["motion"] = where, env.motions[cells.index(where)].name
                break
    return ending


def eval_csv_text(rows: list[dict[str, Any]]) -> str:
    """``eval.csv``: one row per evaluation."""
    out = io.StringIO()
    writer = csv.DictWriter(out, fieldnames=EVAL_FIELDS, lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({key: row[key] for key in EVAL_FIELDS})
    return out.getvalue()


def write_eval_csv(run_dir: str | Path, rows: list[dict[str, Any]]) -> Path | None:
    """Write ``run_dir/eval.csv`` atomically (nothing when there are no rows)."""
    if not rows:
        return None
    path = Path(run_dir) / EVAL_FILE
    atomic_write_text(path, eval_csv_text(rows))
    return path


def read_eval_csv(run_dir: str | Path) -> list[dict[str, Any]]:
    """The rows of ``run_dir/eval.csv`` ([] when there is none or it is unreadable)."""
    path = Path(run_dir) / EVAL_FILE
    try:
        text = path.read_text(encoding="utf-8")
    except OSError:
        return []
    rows = []
    try:
        for raw in csv.DictReader(io.StringIO(text)):
            rows.append(
                {
                    "episode": int(raw["episode"]),
                    "test_episodes": int(raw["test_episodes"]),
                    "goal_rate": float(raw["goal_rate"]),
                    "reward_mean": float(raw["reward_mean"]),
                    "steps_mean": float(raw["steps_mean"]),
                    "collisions": int(raw["collisions"]),
                }
            )
    except (KeyError, TypeError, ValueError):
        return []
    return rows
