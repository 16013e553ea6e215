"""Benchmarks behind ``python main.py bench``: each reports a ratio against a baseline timed
in the same process, so the figures compare like with like on whatever machine runs them.
"""

from __future__ import annotations

import os
import platform
import resource
import time
from pathlib import Path

import numpy as np

from agents.learning.config import AgentConfig
from infra.paths import data_root
from sim.astar import astar
from sim.constants import DELTAS
from sim.env import MazeEnv
from sim.maze import Maze

PAPER_MAZES = data_root() / "saves" / "mazes" / "paper"
#: the committed paper study (results.csv and study.json), whose work ``bench --only projection`` prices
PAPER_STUDY = Path(__file__).resolve().parent.parent / "docs" / "results" / "paper"


def machine() -> str:
    """CPU model, core count, Python and OS, for the results' figures."""
    model = platform.processor() or "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{model}, {os.cpu_count()} cores, Python {platform.python_version()}, {platform.system()} {platform.release()}"


def paper_maze(name: str) -> Maze:
    """A shipped paper maze by name (``env-01`` ...)."""
    return Maze.load(PAPER_MAZES / f"{name}.yaml")


def _timed(seconds: float, body) -> tuple[int, float]:
    """Call ``body()`` (which returns work done) until ``seconds`` pass; (work, elapsed)."""
    done, start = 0, time.perf_counter()
    while True:
        done += body()
        elapsed = time.perf_counter() - start
        if elapsed >= seconds:
            return done, elapsed


def bench_env(seconds: float = 2.0) -> dict:
    """Env steps/s with random actions on env-01, shaped reward, resets included."""
    env = MazeEnv(paper_maze("env-01"), reward="shaped")
    env.reset(seed=0)
    actions = np.random.default_rng(0).integers(8, size=4096).tolist()

    def chunk() -> int:
        for action in actions:
            _, _, terminated, truncated, _ = env.step(action)
            if terminated or truncated:
                env.reset()
        return len(actions)

    steps, elapsed = _timed(seconds, chunk)
    return {"steps_per_second": steps / elapsed}


def bench_guidance(seconds: float = 1.0) -> dict:
    """Next A* action for the agent's cell on env-11-k1: table lookup vs a fresh A* each step."""
    maze = paper_maze("env-11-k1")
    env = MazeEnv(maze)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    cells = []
    while len(cells) < 2000:  # the cells a wandering agent visits
        _, _, terminated, truncated, _ = env.step(int(rng.integers(8)))
        cells.append(env.agent)
        if terminated or truncated:
            env.reset()
    cells = [c for c in cells if c != maze.goal]
    table = env.guidance

    def lookups() -> int:
        for cell in cells:
            table.action(cell)
        return len(cells)

    def searches() -> int:
        for cell in cells[:50]:
            path = astar(maze.walls, cell, maze.goal)
            DELTAS.index((path[1][0] - cell[0], path[1][1] - cell[1]))
        return 50

    n_table, t_table = _timed(seconds, lookups)
    n_astar, t_astar = _timed(seconds, searches)
    table_rate, astar_rate = n_table / t_table, n_astar / t_astar
    return {
        "table_lookups_per_second": table_rate,
        "astar_calls_per_second": astar_rate,
        "speedup": table_rate / astar_rate,
    }


def _dqn_config(**overrides):
    return AgentConfig.for_algo("ddqna", episodes=1_000_000, **overrides)


def bench_train(steps: int = 3000) -> dict:
    """Our trainer (one gradient step per env step) vs stable-baselines3 DQN with train_freq=1.

    Same maze (env-01, shaped reward), hidden widths, batch size, replay size, learning start
    and target update interval; both timed over the same number of env steps after warm-up.
    """
    import torch
    from stable_baselines3 import DQN

    from agents.learning.trainer import Trainer  # torch: the training benchmarks only

    cfg = _dqn_config()
    maze = paper_maze("env-01")
    trainer = Trainer.single(maze, cfg, seed=0)
    env = MazeEnv(maze, reward="shaped")
    model = DQN(
        "MlpPolicy",
        env,
        learning_rate=cfg.learning_rate,
        buffer_size=cfg.replay_size,
        learning_starts=cfg.learning_starts,
        batch_size=cfg.batch_size,
        gamma=cfg.gamma,
        train_freq=1,
        gradient_steps=1,
        target_update_interval=cfg.target_update_every,
        exploration_fraction=0.5,
        policy_kwargs={"net_arch": [cfg.hidden] * 3, "activation_fn": torch.nn.LeakyReLU},
        seed=0,
        device="cpu",
        verbose=0,
    )
    for _ in range(cfg.learning_starts + 50):
        trainer.step()
    model.learn(total_timesteps=cfg.learning_starts + 50)
    # Alternate blocks of both, so a change in the machine's load hits both alike.
    rounds = 6
    block = max(1, steps // rounds)
    t_ours = t_sb3 = 0.0
    for _ in range(rounds):
        start = time.perf_counter()
        for _ in range(block):
            trainer.step()
        t_ours += time.perf_counter() - start
        start = time.perf_counter()
        model.learn(total_timesteps=block, reset_num_timesteps=False)
        t_sb3 += time.perf_counter() - start
    ours, sb3 = rounds * block / t_ours, rounds * block / t_sb3
    return {
        "ours_steps_per_second": ours,
        "sb3_dqn_steps_per_second": sb3,
        "ratio": ours / sb3,
        "hidden": cfg.hidden,
        "batch_size": cfg.batch_size,
    }


def bench_study(steps: int = 1500, k: int = 8, rounds: int = 10) -> dict:
    """Run-updates/s of K separate single-run trainers vs one stacked K-run trainer (DDQNA, env-01).

    The two are timed in alternating blocks (``rounds`` of ``steps / rounds`` steps each), so a
    change in the machine's load during the measurement hits both alike.
    """
    from agents.learning.trainer import Trainer  # torch: the training benchmarks only

    cfg = _dqn_config()
    maze = paper_maze("env-01")
    singles = [Trainer.single(maze, cfg, seed=i) for i in range(k)]
    stacked = Trainer([maze] * k, [cfg] * k, list(range(k)))
    warm = cfg.learning_starts + 50
    for _ in range(warm):
        stacked.step()
        for t in singles:
            t.step()
    block = max(1, steps // rounds)
    t_single = t_stacked = 0.0
    for _ in range(rounds):
        start = time.perf_counter()
        for _ in range(block):
            for t in singles:
                t.step()
        t_single += time.perf_counter() - start
        start = time.perf_counter()
        for _ in range(block):
            stacked.step()
        t_stacked += time.perf_counter() - start
    k1 = rounds * block * k / t_single
    k8 = rounds * block * k / t_stacked
    peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    return {
        "k": k,
        "k1_run_updates_per_second": k1,
        "k8_run_updates_per_second": k8,
        "speedup": k8 / k1,
        "peak_rss_mb": peak_mb,
    }
