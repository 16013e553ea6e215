"""Run folders (docs/usage.md, "Files"): ``run.yaml``, ``model.pt``, ``metrics.csv``, ``train.json``,
``test.json`` and ``plots/learning.png``. Every file is written atomically.

``model.pt`` holds a flat dict of tensors and is only ever read with
``torch.load(..., weights_only=True)``: a run folder someone hands you cannot run code.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import math
import os
import platform
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch
import yaml

from agents.curves import bulk_limits, moving_average
from agents.errors import AgentError
from agents.learning.algorithms import algorithm, is_dqn
from agents.learning.carry import CARRY_NAME, Carry, read_carry_file
from agents.learning.config import AgentConfig
from agents.learning.periodic_eval import write_eval_csv
from agents.learning.policy import QPolicy
from infra.fileio import atomic_write_stream, atomic_write_text
from infra.names import label, safe_component
from infra.tensorfile import load_weights, save_weights
from infra.yamlsafe import YamlFileError, read_yaml
from sim.env import observation_size
from sim.maze import Maze, MazeError

RUN_FORMAT = "ddqna-run/1"
#: the largest ``run.yaml`` read back (a 64 x 64 maze and every setting take a few KiB)
RUN_YAML_LIMIT = 4 << 20
RUNS_ROOT = Path("saves/runs")
METRICS_COLUMNS = (
    "episode",
    "steps",
    "reward",
    "reason",
    "visited_pct",
    "epsilon",
    "loss_mean",
    "astar_share",
    "seconds",
)


def run_name(maze_name: str, algo: str, seed: int) -> str:
    """``maze__algo__seed__time``, as CleanRL names runs: one safe path component whatever the
    maze file calls itself (``../../x`` or ``a/b`` stay inside ``saves/runs``)."""
    return f"{safe_component(maze_name)}__{safe_component(algo, 'algo')}__{int(seed)}__{time.strftime('%Y%m%d-%H%M%S')}"


def package_versions() -> dict[str, str]:
    """Versions of the packages that decide a run's numbers."""
    import gymnasium
    import stable_baselines3

    return {
        "python": platform.python_version(),
        "torch": str(torch.__version__),
        "numpy": str(np.__version__),
        "gymnasium": str(gymnasium.__version__),
        "stable_baselines3": str(stable_baselines3.__version__),
    }


def _json_default(value: Any) -> Any:
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, (np.floating,)):
        return float(value)
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")


def write_json(path: Path, data: Any) -> None:
    """Atomic JSON file (NaN written as null)."""

    def clean(v: Any) -> Any:
        if isinstance(v, float) and not math.isfinite(v):
            return None
        if isinstance(v, dict):
            return {k: clean(x) for k, x in v.items()}
        if isinstance(v, (list, tuple)):
            return [clean(x) for x in v]
        return v

    atomic_write_text(path, json.dumps(clean(data), indent=2, default=_json_default) + "\n")


def metrics_csv_text(history: list[dict[str, Any]]) -> str:
    """The metrics rows as CSV text (empty cell for a missing loss)."""
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    columns = METRICS_COLUMNS + (("maze",) if history and "maze" in history[0] else ())  # multi-maze runs
    writer.writerow(columns)
    for row in history:
        writer.writerow(
            [
                "" if row.get(c) is None else (f"{row[c]:.6g}" if isinstance(row[c], float) else row[c])
                for c in columns
            ]
        )
    return out.getvalue()


def plot_learning(
    path: Path, history: list[dict[str, Any]], title: str, evaluation: list[dict[str, Any]] | None = None
) -> None:
    """``plots/learning.png``: goal rate and reward per episode with moving averages, and the
    periodic test goal rate (``eval.csv`` rows) beside the training one."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    episodes = np.array([h["episode"] for h in history]) + 1
    goals = np.array([h["reason"] == "goal" for h in history], dtype=float)
    rewards = np.array([h["reward"] for h in history], dtype=float)
    window = max(1, min(100, len(history)))

    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    ax1.plot(
        episodes,
        100 * moving_average(goals, window),
        color="tab:green",
        label=f"training (with A* and ε), mean of last {window}",
    )
    if evaluation:
        ax1.plot(
            [row["episode"] for row in evaluation],
            [100 * row["goal_rate"] for row in evaluation],
            color="tab:red",
            marker="o",
            markersize=3,
            label=f"test (the network alone), {evaluation[-1]['test_episodes']} episodes",
        )
    ax1.legend(loc="upper left", fontsize="small")
    ax1.set_ylabel("goal rate (%)")
    ax1.set_ylim(-2, 102)
    ax1.set_title(title)
    ax2.plot(episodes, rewards, color="tab:blue", alpha=0.25, linewidth=0.6, label="episode")
    ax2.plot(episodes, moving_average(rewards, window), color="tab:blue", label=f"mean of last {window}")
    if len(rewards):  # the bulk, as the app's live plot shows it: a few looping episodes go off the axis
        lo, hi = bulk_limits(rewards)
        ax2.set_ylim(lo - 0.05 * (hi - lo), hi + 0.05 * (hi - lo))
        beyond = int(((rewards < lo) | (rewards > hi)).sum())
        if beyond:
            ax2.text(
                0.01,
                0.03,
                f"{beyond} episode{'' if beyond == 1 else 's'} beyond the axis (lowest {rewards.min():,.0f})",
                transform=ax2.transAxes,
                fontsize="small",
                color="tab:gray",
            )
    ax2.set_ylabel("reward")
    ax2.set_xlabel("episode")
    ax2.legend(loc="lower right")
    fig.tight_layout()
    atomic_write_stream(path, lambda handle: fig.savefig(handle, format="png", dpi=90))
    plt.close(fig)


def run_fingerprint(maze: Maze, config: AgentConfig, seed: int, family: str | None = None) -> str:
    """SHA-256 of what decides a run's numbers: the maze's content, every setting (less the
    ones added later, at their earlier value: ``AgentConfig.identity``), the seed (and the
    family spec). Recorded in ``run.yaml`` and in checkpoints, so a study never counts a run
    of an edited maze as finished and a resume never continues on another maze."""
    data = {"maze": maze.to_dict(), "config": config.identity(), "seed": int(seed), "family": family}
    canonical = json.dumps(data, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(canonical.encode("utf-8")).hexdigest()


def _created(run_yaml: Path) -> str | None:
    """The ``created`` time of an existing ``run.yaml`` (kept when the run is written again)."""
    try:
        meta = read_yaml(run_yaml, RUN_YAML_LIMIT, "a run.yaml").data
    except (OSError, ValueError):  # missing, damaged, not YAML: a new time
        return None
    created = meta.get("created") if isinstance(meta, dict) else None
    return created if isinstance(created, str) and len(created) <= 64 else None


def write_run_yaml(
    run_dir: Path,
    *,
    maze: Maze,
    config: AgentConfig,
    seed: int,
    family: str | None = None,
    started_from: str | None = None,
    testing: dict[str, int] | None = None,
) -> None:
    """``run.yaml``: format version, algorithm, full config, the maze, seed, package versions,
    the run's fingerprint (and the maze family spec of a multi-maze run; ``maze`` is then its
    first maze; the run it started from under the sequential protocol; and ``testing``, how
    it is tested: ``RunSpec.testing``). Written again when the run is finished; ``created``
    stays the first time."""
    run_dir = Path(run_dir)
    meta = {
        "format": RUN_FORMAT,
        "algo": config.algo,
        "seed": int(seed),
        "config": config.to_dict(),
        "maze": maze.to_dict(),
        "fingerprint": run_fingerprint(maze, config, seed, family or None),
        "versions": package_versions(),
        "created": _created(run_dir / "run.yaml") or time.strftime("%Y-%m-%dT%H:%M:%S"),
    }
    if family:
        meta["family"] = family
    if started_from:
        meta["started_from"] = started_from
    if testing:
        meta["testing"] = dict(testing)
    atomic_write_text(run_dir / "run.yaml", yaml.safe_dump(meta, sort_keys=False))


def read_run_meta(run_dir: Path) -> dict[str, Any]:
    """``run.yaml`` of a run folder as a mapping in this program's format; ``AgentError`` otherwise."""
    run_dir = Path(run_dir)
    if not os.path.isdir(run_dir):  # Path.is_dir raised OSError for a too-long name
        if os.path.lexists(run_dir):
            raise AgentError(f"{run_dir}: is a file, not a run folder")
        raise AgentError(f"{run_dir}: no such run folder")
    meta_path = run_dir / "run.yaml"
    try:
        meta = read_yaml(meta_path, RUN_YAML_LIMIT, "a run.yaml").data
    except YamlFileError as exc:
        if exc.kind == "missing":
            raise AgentError(f"{meta_path}: missing; {run_dir} is not a run folder") from None
        raise AgentError(str(exc)) from None
    if not isinstance(meta, dict):
        raise AgentError(f"{meta_path}: must be a mapping")
    if meta.get("format") != RUN_FORMAT:
        raise AgentError(
            f"{meta_path}: format is {meta.get('format')!r}; this program reads {RUN_FORMAT!r} runs"
        )
    return meta


def read_run_yaml(run_dir: Path) -> tuple[AgentConfig, Maze, int]:
    """Read and check ``run.yaml``: (config, maze, seed); problems raise ``AgentError``."""
    meta = read_run_meta(run_dir)
    meta_path = Path(run_dir) / "run.yaml"
    for key in ("algo", "seed", "config", "maze"):
        if key not in meta:
            raise AgentError(f"{meta_path}: field {key!r} is missing")
    config = AgentConfig.from_dict(meta["config"], source=f"{meta_path}: config")
    if config.algo != meta["algo"]:
        raise AgentError(f"{meta_path}: algo {meta['algo']!r} does not match config algo {config.algo!r}")
    try:
        maze = Maze.from_dict(meta["maze"], source=f"{meta_path}: maze")
    except MazeError as exc:
        raise AgentError(str(exc)) from None
    seed = meta["seed"]
    if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:  # gymnasium refuses negative seeds
        raise AgentError(f"{meta_path}: seed must be a non-negative integer")
    return config, maze, seed


def _optional_text(run_dir: Path, key: str, what: str) -> str | None:
    value = read_run_meta(run_dir).get(key)
    if value is not None and not isinstance(value, str):
        raise AgentError(f"{Path(run_dir) / 'run.yaml'}: field {key!r} must be {what}")
    return value


def read_run_family(run_dir: Path) -> str | None:
    """The maze family spec of a multi-maze run (``None`` for a one-maze run)."""
    return _optional_text(run_dir, "family", "a maze family spec")


#: the keys of ``run.yaml``'s ``testing`` (``agents.runs.jobs.RunSpec.testing``)
TESTING_KEYS = ("test_episodes", "eval_every", "eval_episodes")


def read_run_testing(run_dir: Path) -> dict[str, int]:
    """How the run in ``run_dir`` was being tested (``run.yaml``'s ``testing``; empty for a
    run written before it was recorded). The ranges are the ``train`` command's to check."""
    path = Path(run_dir) / "run.yaml"
    testing = read_run_meta(run_dir).get("testing")
    testing = {} if testing is None else testing
    if not isinstance(testing, dict) or not all(
        key in TESTING_KEYS and isinstance(value, int) and not isinstance(value, bool)
        for key, value in testing.items()
    ):
        raise AgentError(f"{path}: field 'testing' must map {', '.join(TESTING_KEYS)} to whole numbers")
    return dict(testing)


def read_run_started_from(run_dir: Path) -> str | None:
    """The run a sequential-protocol run started from, as ``run.yaml`` records it (or None)."""
    return _optional_text(run_dir, "started_from", "a run folder")


def write_run(
    run_dir: Path,
    *,
    maze: Maze,
    config: AgentConfig,
    seed: int,
    weights: dict[str, torch.Tensor],
    history: list[dict[str, Any]],
    train_stats: dict[str, Any],
    plot: bool = True,
    family: str | None = None,
    evaluation: list[dict[str, Any]] | None = None,
    started_from: str | None = None,
    testing: dict[str, int] | None = None,
) -> None:
    """Write everything of a trained run except ``test.json`` (``evaluation``: the periodic test rows, ``eval.csv``)."""
    write_run_yaml(
        run_dir,
        maze=maze,
        config=config,
        seed=seed,
        family=family,
        started_from=started_from,
        testing=testing,
    )
    run_dir = Path(run_dir)
    save_weights(run_dir / "model.pt", weights)
    atomic_write_text(run_dir / "metrics.csv", metrics_csv_text(history))
    goals = sum(h["reason"] == "goal" for h in history)
    summary = {
        "algo": config.algo,
        "maze": maze.name,
        "seed": int(seed),
        "episodes": len(history),
        "goal_rate": goals / len(history) if history else 0.0,
        "steps_mean": float(np.mean([h["steps"] for h in history])) if history else 0.0,
        "reward_mean": float(np.mean([h["reward"] for h in history])) if history else 0.0,
        "visited_pct_mean": float(np.mean([h["visited_pct"] for h in history])) if history else 0.0,
        **train_stats,
    }
    if evaluation:
        write_eval_csv(run_dir, evaluation)
    if plot and history:
        plot_learning(
            run_dir / "plots" / "learning.png",
            history,
            f"{config.algo} on {label(maze.name)} (seed {seed})",
            evaluation,
        )
    # train.json last: with it (and model.pt) the run counts as trained, so a run stopped
    # while its files were being written is trained again on --resume, never half-kept
    write_json(run_dir / "train.json", summary)


@dataclass
class LoadedRun:
    """A run folder read back: its settings, maze and weights (validated against each other)."""

    path: Path
    algo: str
    seed: int
    config: AgentConfig
    maze: Maze
    weights: dict[str, torch.Tensor]

    def policy(self, maze: Maze | None = None, mode: str = "greedy", seed: int | None = None):
        """The run's test-time policy for ``maze`` in test ``mode``: ``greedy`` (argmax Q, or the
        SB3 deterministic policy), ``dropout`` (a DQN-family network with its training dropout
        on) or ``sampled`` (an SB3 policy's sampled actions); the last two draw from ``seed``
        (default: the run's). ``AgentError`` for a mode the run cannot be tested in."""
        maze = maze or self.maze
        check_network_fits(self, maze)
        loader, modes = POLICY_LOADERS[algorithm(self.algo).family]
        if mode not in modes:
            raise AgentError(
                f"{self.path}: a {self.algo} run is tested in mode {' or '.join(modes)}, not {mode!r}"
            )
        if mode == "dropout" and self.config.dropout <= 0:
            raise AgentError(
                f"{self.path}: trained without dropout (dropout 0): its dropout test is its greedy test"
            )
        return loader(self, maze, mode, self.seed if seed is None else seed)


def _q_policy(run: LoadedRun, _maze: Maze, mode: str, seed: int):
    return QPolicy.for_config(run.weights, run.config, mode=mode, seed=seed)


def _sb3_policy(run: LoadedRun, maze: Maze, mode: str, seed: int):
    from agents.baselines.sb3 import load_sb3_policy  # stable-baselines3 loads only for its runs

    return load_sb3_policy(run.algo, maze, run.path / "model.pt", deterministic=mode == "greedy", seed=seed)


#: how the policy of a run folder is loaded, and the test modes it has, by its algorithm's family
POLICY_LOADERS = {"dqn": (_q_policy, ("greedy", "dropout")), "sb3": (_sb3_policy, ("greedy", "sampled"))}


def check_network_fits(run: LoadedRun, maze: Maze) -> None:
    """Raise ``AgentError`` when the run's network cannot drive ``maze`` with its observation."""
    if run.config.obs in ("position", "onehot") and maze.shape != run.maze.shape:
        raise AgentError(
            f"{run.path}: the run was trained on a {run.maze.rows}x{run.maze.cols} maze with position observations; "
            f"it cannot drive a {maze.rows}x{maze.cols} maze (train a run on this maze, or use --obs local)"
        )
    if is_dqn(run.algo):
        # a model.pt with a missing, extra or non-float tensor is damaged (it was a KeyError or a warning later)
        expected_keys = {f"layers.{i}.{part}" for i in range(4) for part in ("weight", "bias")}
        odd = sorted(expected_keys ^ set(run.weights)) + sorted(
            k for k in expected_keys & set(run.weights) if not run.weights[k].is_floating_point()
        )
        if odd:
            raise AgentError(
                f"{run.path}/model.pt: tensor {odd[0]!r} is missing, unexpected or not floating point; the file is damaged"
            )
        first = run.weights.get("layers.0.weight")
        expected = observation_size(run.config.obs, run.config.local_view, run.maze.shape)
        if first is None or first.ndim != 2 or first.shape[0] != expected:
            got = None if first is None else tuple(first.shape)
            raise AgentError(
                f"{run.path}/model.pt: the network takes {got[0] if got else '?'} inputs but '{run.config.obs}' observations have {expected}; the run folder is inconsistent"
            )
        last = run.weights.get("layers.3.weight")
        if last is None or last.ndim != 2 or last.shape[1] != 8:
            raise AgentError(f"{run.path}/model.pt: the network does not output 8 action values")


def load_run(run_dir: str | Path) -> LoadedRun:
    """Read and check a run folder; every problem raises ``AgentError`` with one clear line."""
    run_dir = Path(run_dir)
    config, maze, seed = read_run_yaml(run_dir)
    weights = load_weights(run_dir / "model.pt")
    run = LoadedRun(run_dir, config.algo, seed, config, maze, weights)
    check_network_fits(run, maze)
    return run


def load_run_carry(folder: Path):
    """What a run folder hands on to a run that starts from it (the sequential protocol): its
    ``carry.pt`` (weights, target, Adam, replay), else its ``model.pt`` (the weights alone)."""
    folder = Path(folder)
    if (folder / CARRY_NAME).exists():
        carry = read_carry_file(folder / CARRY_NAME)
        carry.source = carry.source or folder.name
        return carry
    return Carry.from_weights(folder.name, load_weights(folder / "model.pt"))
