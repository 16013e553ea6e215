"""The one test-episode evaluator (docs/algorithm.md, section 7; ``test.json``).

Every algorithm is tested through :func:`evaluate`: the DDQN family, the stable-baselines3
baselines and the classical planners all implement :class:`Policy` and are run for a number
of episodes on one maze with a fixed seed. The result carries the ``test.json`` summary and
one record per episode (with the agent's and the obstacles' paths, so the GUI can replay an
episode).

Seeding: the env is reset with ``seed=seed`` for the first episode and without a seed after
that, so the whole sequence of episodes (obstacle motion included) is a deterministic
function of ``seed`` for a deterministic policy.
"""

from __future__ import annotations

import json
import math
import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol, runtime_checkable

import numpy as np

from agents.baselines.planners import PLANNER_REWARD, PLANNERS, PlannerError, make_planner
from agents.errors import AgentError
from infra.fileio import atomic_write_all, read_input_bytes
from sim.astar import astar
from sim.env import ENV_DEFAULTS, REASONS, EnvOptions, MazeEnv, visited_pct
from sim.maze import Maze

#: Keys of ``test.json``, in the order they are written (docs/design.md, "Files and commands"); ``mode`` (how
#: the policy chose its actions: ``greedy``, ``dropout`` or ``sampled``) came last, later than the
#: others, so a run folder written before it is read without it (:data:`RESULT_KEYS`).
RESULT_KEYS = (
    "algo",
    "maze",
    "episodes",
    "seed",
    "goal_rate",
    "end_reasons",
    "steps_mean",
    "steps_sd",
    "visited_pct_mean",
    "reward_mean",
    "seconds_mean",
    "shortest_path_steps",
    "path_ratio_mean",
)
SUMMARY_KEYS = (*RESULT_KEYS, "mode")
#: The test modes: greedy (argmax, dropout off: the primary figure), ``dropout`` (a DQN-family
#: network with its training dropout left on) and ``sampled`` (an SB3 policy's sampled actions).
TEST_MODES = ("greedy", "dropout", "sampled")
TEST_EPISODES_FORMAT = "ddqna-test-episodes/1"
#: Resource bounds of one evaluation: episodes, and episodes x max_steps when paths
#: are recorded (about 160 bytes a step are kept for test_episodes.json: 5M steps ~ 1 GB).
MAX_TEST_EPISODES = 1_000_000
MAX_TEST_STEPS = 5_000_000


def check_test_size(episodes: int, max_steps: int, record_paths: bool = True) -> None:
    """Raise ``AgentError`` naming the limit when a test of ``episodes`` episodes would not fit in memory."""
    if episodes > MAX_TEST_EPISODES:
        raise AgentError(f"{episodes} test episodes: the limit is {MAX_TEST_EPISODES}")
    if record_paths and episodes * max_steps > MAX_TEST_STEPS:
        raise AgentError(
            f"{episodes} test episodes of up to max_steps {max_steps} steps are {episodes * max_steps} steps; "
            f"the limit is {MAX_TEST_STEPS} (every step's cells are kept for test_episodes.json): test fewer episodes"
        )


@runtime_checkable
class Policy(Protocol):
    """What :func:`evaluate` drives: anything that picks an action from an observation."""

    def reset(self, env: MazeEnv) -> None:
        """Called after ``env.reset()`` at the start of every test episode."""

    def act(self, obs: np.ndarray, env: MazeEnv) -> int:
        """The action (0..7) to take from observation ``obs``; ``env`` may be inspected, not stepped."""


@dataclass
class EvaluationResult:
    """The ``test.json`` summary and the per-episode records of one evaluation."""

    summary: dict[str, Any]
    episodes: list[dict[str, Any]] = field(default_factory=list)


def shortest_path_steps(maze: Maze) -> int | None:
    """Moves on the static A* path from start to goal (``None`` when the goal is unreachable).

    Every shortest path has the same number of moves: its cost is a + b*sqrt(2) with integer
    orthogonal count a and diagonal count b, and sqrt(2) is irrational.
    """
    path = astar(maze.walls, maze.start, maze.goal)
    return None if path is None else len(path) - 1


def evaluate(
    policy: Policy,
    maze: Maze,
    *,
    episodes: int,
    seed: int,
    algo: str,
    options: EnvOptions = ENV_DEFAULTS,
    record_paths: bool = True,
    **settings: Any,
) -> EvaluationResult:
    """Run ``episodes`` test episodes of ``policy`` on ``maze`` and summarise them.

    ``reward`` is the env reward mode whose episode returns make ``reward_mean`` (use the
    algorithm's training reward). ``steps_sd`` is the sample standard deviation (0.0 for a
    single episode). ``path_ratio_mean`` averages steps / ``shortest_path_steps`` over the
    goal-reaching episodes and is ``None`` when no episode reached the goal. With
    ``record_paths=False`` the per-episode ``path`` and ``obstacle_paths`` are ``None``.
    The env is built from ``options`` (a run's ``AgentConfig.env()``) with any of its fields
    given as ``settings`` on top (``reward``, ``max_steps``, ...).
    """
    if not isinstance(episodes, int) or episodes < 1:
        raise ValueError(f"episodes must be a positive integer, got {episodes!r}")
    options = options.with_(**settings)
    check_test_size(episodes, options.max_steps, record_paths)  # refuse up front, before memory runs out
    env = MazeEnv(maze, options=options)
    records: list[dict[str, Any]] = []
    for index in range(episodes):
        observation, info = env.reset(seed=int(seed) if index == 0 else None)
        start_time = time.perf_counter()
        policy.reset(env)
        path = [list(env.agent)] if record_paths else None
        obstacle_paths = [[list(cell)] for cell in env.obstacle_cells] if record_paths else None
        total = 0.0
        while True:
            action = int(policy.act(observation, env))
            observation, step_reward, terminated, truncated, info = env.step(action)
            total += step_reward
            if record_paths:
                path.append(list(env.agent))
                for trail, cell in zip(obstacle_paths, env.obstacle_cells):
                    trail.append(list(cell))
            if terminated or truncated:
                break
        seconds = time.perf_counter() - start_time
        records.append(
            {
                "episode": index + 1,
                "steps": int(info["steps"]),
                "reward": float(total),
                "reason": info["reason"],
                "visited_pct": visited_pct(int(info["visited"]), maze),
                "seconds": seconds,
                "path": path,
                "obstacle_paths": obstacle_paths,
            }
        )
    summary = {**summarise(records, maze, algo=algo, seed=seed), "mode": policy_test_mode(policy)}
    return EvaluationResult(summary=summary, episodes=records)


def policy_test_mode(policy: Policy) -> str:
    """The test mode ``policy`` acts in (its ``test_mode``; planners and greedy networks: ``greedy``)."""
    return str(getattr(policy, "test_mode", "greedy"))


def summarise(records: list[dict[str, Any]], maze: Maze, *, algo: str, seed: int) -> dict[str, Any]:
    """The ``test.json`` figures of per-episode records (keys exactly :data:`RESULT_KEYS`)."""
    n = len(records)
    steps = np.array([r["steps"] for r in records], dtype=float)
    reasons = {reason: 0 for reason in REASONS}
    for record in records:
        reasons[record["reason"]] = reasons.get(record["reason"], 0) + 1
    shortest = shortest_path_steps(maze)
    goal_steps = [r["steps"] for r in records if r["reason"] == "goal"]
    if goal_steps and shortest:
        path_ratio = float(np.mean([s / shortest for s in goal_steps]))
    else:
        path_ratio = None
    summary = {
        "algo": algo,
        "maze": maze.name,
        "episodes": n,
        "seed": int(seed),
        "goal_rate": reasons["goal"] / n if n else 0.0,
        "end_reasons": reasons,
        "steps_mean": float(steps.mean()) if n else 0.0,
        "steps_sd": float(steps.std(ddof=1)) if n > 1 else 0.0,
        "visited_pct_mean": float(np.mean([r["visited_pct"] for r in records])) if n else 0.0,
        "reward_mean": float(np.mean([r["reward"] for r in records])) if n else 0.0,
        "seconds_mean": float(np.mean([r["seconds"] for r in records])) if n else 0.0,
        "shortest_path_steps": shortest,
        "path_ratio_mean": path_ratio,
    }
    assert tuple(summary) == RESULT_KEYS
    return summary


def _json_safe(value: Any) -> Any:
    """Plain JSON data: numpy scalars to Python, non-finite floats to ``None``."""
    if isinstance(value, dict):
        return {str(k): _json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def write_test_json(
    run_dir: str | os.PathLike, summary: dict[str, Any], episodes: list[dict[str, Any]] | None = None
) -> Path:
    """Write ``run_dir/test.json`` (the summary) and ``run_dir/test_episodes.json``, atomically.

    ``test_episodes.json`` is ``{"format": "ddqna-test-episodes/1", "algo", "maze", "seed",
    "episodes": [...]}`` with the per-episode records (paths included) for the GUI's replay.
    It is skipped when ``episodes`` is ``None``. Returns the path of ``test.json``.
    """
    run_dir = Path(run_dir)
    test_path = run_dir / "test.json"
    files: list[tuple[Path, bytes]] = []
    if episodes is not None:
        payload = {
            "format": TEST_EPISODES_FORMAT,
            "algo": summary.get("algo"),
            "maze": summary.get("maze"),
            "seed": summary.get("seed"),
            "episodes": episodes,
        }
        text = json.dumps(_json_safe(payload), separators=(",", ":")) + "\n"
        files.append((run_dir / "test_episodes.json", text.encode("utf-8")))
    files.append((test_path, (json.dumps(_json_safe(summary), indent=2) + "\n").encode("utf-8")))
    # both or neither: a full disk left an old test.json beside a new test_episodes.json
    atomic_write_all(files)
    return test_path


def read_test_episodes(run_dir: str | os.PathLike) -> list[dict[str, Any]]:
    """The per-episode records of ``run_dir/test_episodes.json`` (for the replay scene)."""
    try:
        data = json.loads(read_input_bytes(Path(run_dir) / "test_episodes.json"))
    except RecursionError:  # a deeply nested file was a traceback in screenshot --run
        raise ValueError(f"{run_dir}/test_episodes.json: nested too deeply") from None
    if (
        not isinstance(data, dict)
        or data.get("format") != TEST_EPISODES_FORMAT
        or not isinstance(data.get("episodes"), list)
    ):
        raise ValueError(f"{run_dir}/test_episodes.json: not a {TEST_EPISODES_FORMAT} file")

    # callers index episodes and cells; a record of another shape was an AttributeError / TypeError
    def is_path(p: Any) -> bool:
        return isinstance(p, list) and all(
            isinstance(c, list) and len(c) == 2 and all(type(v) is int for v in c) for c in p
        )

    for i, episode in enumerate(data["episodes"]):
        if (
            not isinstance(episode, dict)
            or not (episode.get("path") is None or is_path(episode["path"]))
            or not (
                episode.get("obstacle_paths") is None
                or (
                    isinstance(episode["obstacle_paths"], list)
                    and all(map(is_path, episode["obstacle_paths"]))
                )
            )
        ):
            raise ValueError(
                f"{run_dir}/test_episodes.json: episode {i} is not a test record with [row, col] paths"
            )
    return data["episodes"]


def evaluate_family(
    policy_for,
    mazes: list[Maze],
    *,
    episodes: int,
    seed: int,
    algo: str,
    family: str,
    **env_kwargs: Any,
) -> dict[str, Any]:
    """Test on every maze of a family: ``episodes`` per maze, seeds ``seed + i``.

    ``policy_for(maze)`` returns the policy for one maze (the same trained network for all of
    them, or a planner built for that maze). The result has the ``test.json`` keys over all
    episodes (``maze`` is the family spec, ``shortest_path_steps`` None) plus ``per_maze``:
    each maze's goal rate, mean steps and path ratio; ``path_ratio_mean`` is steps ÷ that
    maze's A* steps, averaged over every goal-reaching episode; ``path_ratio_median`` is their
    median and ``path_ratio_over_2`` the share of them longer than twice the shortest path (a few
    long wanders move the mean, not the median).
    """
    records: list[dict[str, Any]] = []
    per_maze = []
    ratios: list[float] = []
    mode = "greedy"
    for i, maze in enumerate(mazes):
        policy = policy_for(maze)
        mode = policy_test_mode(policy)
        result = evaluate(
            policy,
            maze,
            episodes=episodes,
            seed=int(seed) + i,
            algo=algo,
            record_paths=False,
            **env_kwargs,
        )
        records.extend(result.episodes)
        shortest = shortest_path_steps(maze)
        ratios.extend(r["steps"] / shortest for r in result.episodes if r["reason"] == "goal" and shortest)
        s = result.summary
        per_maze.append(
            {
                "maze": maze.name,
                "goal_rate": s["goal_rate"],
                "steps_mean": s["steps_mean"],
                "shortest_path_steps": s["shortest_path_steps"],
                "path_ratio_mean": s["path_ratio_mean"],
            }
        )
    summary = summarise(records, mazes[0], algo=algo, seed=seed)
    summary.update(
        maze=family,
        shortest_path_steps=None,
        path_ratio_mean=float(np.mean(ratios)) if ratios else None,
        path_ratio_median=float(np.median(ratios)) if ratios else None,
        path_ratio_over_2=float(np.mean(np.asarray(ratios) > 2.0)) if ratios else None,
        mode=mode,
    )
    summary["per_maze"] = per_maze
    return summary


def run_planner_test(
    name: str,
    maze_path: str | os.PathLike,
    episodes: int,
    seed: int,
    out_dir: str | os.PathLike,
    *,
    max_steps: int = ENV_DEFAULTS.max_steps,
    blocked_move: str = ENV_DEFAULTS.blocked_move,
    reward: str = PLANNER_REWARD,
) -> dict[str, Any]:
    """Load the maze, test planner ``name`` on it, write ``out_dir/test.json`` and return the summary.

    Raises :class:`sim.maze.MazeError` for a bad maze file and :class:`PlannerError` for an
    unknown planner or a bad episode count (both ``ValueError``: the CLI prints one line and
    exits 2). ``test_episodes.json`` is written beside ``test.json`` for the replay scene.
    """
    if name not in PLANNERS:  # before the maze is read: the name is the likelier slip
        make_planner(name, None)  # raises PlannerError naming the choices
    maze = Maze.load(maze_path)
    policy = make_planner(name, maze)
    if not isinstance(episodes, int) or isinstance(episodes, bool) or episodes < 1:
        raise PlannerError(f"--episodes must be a positive integer, got {episodes!r}")
    result = evaluate(
        policy,
        maze,
        episodes=episodes,
        seed=int(seed),
        algo=name,
        reward=reward,
        max_steps=max_steps,
        blocked_move=blocked_move,
    )
    write_test_json(out_dir, result.summary, result.episodes)
    return result.summary
