"""Checks a read checkpoint against its run (``run.yaml``'s settings and maze) before use.

``agents.learning.checkpoint.load_checkpoint`` calls :func:`validate_checkpoint` before it changes
the trainer. A damaged or edited checkpoint is refused with one line naming the field,
instead of being trained on (``episode: -5`` gave duplicate metrics rows, NaN weights were
trained and tested) or failing later with a traceback (an agent off a smaller maze, an
``epsilon`` that is text, an observation of the wrong length).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import torch

from agents.errors import AgentError
from sim.constants import N_ACTIONS
from sim.motions import Ground, motion_for

SOURCES = ("random", "astar", "network")


class _Bad(AgentError):
    """One problem with one field."""


def _fail(path: Path, where: str, problem: str) -> _Bad:
    return _Bad(
        f"{path}: {where}: {problem}; the checkpoint is damaged or not of this run "
        "(delete the checkpoint folder to train from scratch)"
    )


def _int(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _cell(value: Any, rows: int, cols: int) -> bool:
    return (
        isinstance(value, list)
        and len(value) == 2
        and all(_int(v) for v in value)
        and 0 <= value[0] < rows
        and 0 <= value[1] < cols
    )


def _tensors(value: Any) -> list[torch.Tensor]:
    """Every tensor inside nested dicts and lists."""
    if isinstance(value, torch.Tensor):
        return [value]
    if isinstance(value, dict):
        return [t for v in value.values() for t in _tensors(v)]
    if isinstance(value, (list, tuple)):
        return [t for v in value for t in _tensors(v)]
    return []


def _finite(path: Path, where: str, value: Any) -> None:
    for tensor in _tensors(value):
        if tensor.is_floating_point() and not bool(torch.isfinite(tensor).all()):
            raise _fail(path, where, "holds NaN or infinite values")


def stack_slots(meta: dict[str, Any]) -> int | None:
    """How many runs the saved network stack (weights, Adam state, replay) holds; None when
    ``dropout_rngs`` cannot say.

    The stack holds the unfinished runs; when the last runs finish they stay in it (a one-run
    trainer trains on from there with "train more"), so a finished checkpoint holds the runs
    that finished last: at least one, at most every run."""
    rngs, active, runs = meta.get("dropout_rngs"), meta.get("active"), meta.get("runs")
    if not isinstance(rngs, list) or not isinstance(active, list) or not isinstance(runs, list):
        return None
    if active:
        return len(rngs) if len(rngs) == len(active) else None
    return len(rngs) if 0 <= len(rngs) <= len(runs) else None


def validate_checkpoint(trainer, path: Path, data: Any, meta: Any) -> None:
    """Raise ``AgentError`` unless the checkpoint fits ``trainer`` (built from ``run.yaml``)."""
    if not isinstance(data, dict) or not isinstance(meta, dict):
        raise _fail(path, "contents", "not a checkpoint's mapping")
    runs = meta.get("runs")
    if (
        not isinstance(runs, list)
        or len(runs) != len(trainer.runs)
        or not all(isinstance(r, dict) for r in runs)
    ):
        raise _fail(path, "runs", f"must list {len(trainer.runs)} run(s)")
    active = meta.get("active")
    if (
        not isinstance(active, list)
        or not all(_int(i) for i in active)
        or active != sorted(set(active))
        or any(not 0 <= i < len(runs) for i in active)
    ):
        raise _fail(path, "active", "must list the unfinished runs' indices in order")
    if not _int(meta.get("total_steps")) or meta["total_steps"] < 0:
        raise _fail(path, "total_steps", "must be a non-negative integer")
    for key in ("learner", "replay", "final_weights"):
        if not isinstance(data.get(key), dict):
            raise _fail(path, key, "is missing")
    rngs = meta.get("dropout_rngs")
    slots = stack_slots(meta)
    if not isinstance(rngs, list) or not all(isinstance(r, dict) for r in rngs) or slots is None:
        # [] resumed with fresh dropout generators and diverged from the uninterrupted run
        raise _fail(
            path,
            "dropout_rngs",
            f"must hold one generator state per unfinished run ({len(active)})"
            if active
            else f"must hold at most {len(runs)} generator state(s), one per run the network stack still holds",
        )
    walls = meta.get("wall_seconds")
    if walls is not None and (
        not isinstance(walls, list)
        or len(walls) != len(runs)
        or not all(_number(w) and w >= 0 for w in walls)
    ):
        raise _fail(path, "wall_seconds", f"must be {len(runs)} non-negative number(s) of seconds")
    fingerprints = meta.get("fingerprints")
    if fingerprints is not None and (
        not isinstance(fingerprints, list)
        or len(fingerprints) != len(runs)
        or not all(isinstance(f, str) for f in fingerprints)
    ):
        raise _fail(path, "fingerprints", f"must be {len(runs)} text fingerprint(s)")
    if slots:
        _check_replay(path, data["replay"], trainer, slots)
    # the Adam moments may overflow in a diverging run (its state, not damage): weights only
    learner = data["learner"]
    weights = {k: v for k, v in learner.items() if k != "optimizer"} if isinstance(learner, dict) else learner
    _finite(path, "the network weights or target", weights)
    run_steps = learner.get("run_steps") if isinstance(learner, dict) else None
    if run_steps is not None and (
        not isinstance(run_steps, torch.Tensor)
        or tuple(run_steps.shape) != (slots,)
        or bool((run_steps < 0).any())
    ):
        raise _fail(
            path, "learner run_steps", f"must be {slots} Adam step count(s), one per run in the network stack"
        )
    _finite(path, "the replay memory", data["replay"])
    _finite(path, "a finished run's weights", data["final_weights"])
    carries = data.get("carries", {})  # absent in checkpoints written before carries were kept
    finished = {str(i) for i in range(len(runs)) if i not in active}
    if not isinstance(carries, dict) or not set(carries) <= finished:
        raise _fail(path, "carries", "must map finished runs' indices to what each hands on")
    for i, (state, saved) in enumerate(zip(trainer.runs, runs)):
        _check_run(path, f"run {i}", state, saved, i in active, trainer.obs_dim)


def _check_replay(path: Path, replay: dict[str, Any], trainer, n_runs: int) -> None:
    """Positions and contents of the replay memory in range: an action of 99 or a position
    past the end was an IndexError mid-training, not a refusal."""
    capacity, obs_dim = trainer.replay.capacity, trainer.obs_dim
    size = replay.get("size")
    if not _int(size) or not 0 <= size <= capacity:
        raise _fail(path, "replay size", f"{size!r} is outside 0..{capacity} (replay_size in run.yaml)")
    if "sizes" in replay:  # runs carried from different earlier runs: one size and position each
        _check_run_rings(path, replay, size, capacity, n_runs)
    else:
        _check_ring(path, size, replay.get("position"), capacity)
    shapes = {
        "obs": (n_runs, size, obs_dim),
        "next_obs": (n_runs, size, obs_dim),
        "actions": (n_runs, size),
        "rewards": (n_runs, size),
        "terminated": (n_runs, size),
        "next_mask": (n_runs, size, N_ACTIONS),
    }
    for name, shape in shapes.items():
        tensor = replay.get(name)
        if tensor is None and name == "next_mask":
            continue  # checkpoints from before the action mask: every move allowed
        if not isinstance(tensor, torch.Tensor) or tuple(tensor.shape) != shape:
            got = tuple(tensor.shape) if isinstance(tensor, torch.Tensor) else type(tensor).__name__
            raise _fail(path, f"replay {name}", f"must be shaped {shape}, got {got}")
    actions = replay["actions"]
    if actions.is_floating_point() or actions.dtype == torch.bool:
        raise _fail(path, "replay actions", "must be integers")
    if size and (int(actions.min()) < 0 or int(actions.max()) >= N_ACTIONS):
        raise _fail(path, "replay actions", f"must be in 0..{N_ACTIONS - 1}")
    for name in ("terminated", "next_mask"):
        tensor = replay.get(name)
        if tensor is not None and size and not bool(((tensor == 0) | (tensor == 1)).all()):
            raise _fail(path, f"replay {name}", "must hold only 0 and 1")


def _check_ring(path: Path, size: Any, position: Any, capacity: int) -> None:
    """One ring's write position fits its size: a position past the end was an IndexError."""
    if not _int(position) or not 0 <= position < capacity or (size < capacity and position != size):
        raise _fail(path, "replay position", f"{position!r} does not fit a memory of {size} of {capacity}")


def _check_run_rings(path: Path, replay: dict[str, Any], size: int, capacity: int, n_runs: int) -> None:
    """Per-run sizes and positions: one each, the largest size being the rows stored."""
    sizes, positions = replay.get("sizes"), replay.get("positions")
    for name, value in (("sizes", sizes), ("positions", positions)):
        if (
            not isinstance(value, torch.Tensor)
            or tuple(value.shape) != (n_runs,)
            or value.is_floating_point()
            or value.dtype == torch.bool
        ):
            raise _fail(path, f"replay {name}", f"must be {n_runs} integer(s), one per unfinished run")
    if n_runs and int(sizes.max()) != size or bool((sizes < 0).any()):
        raise _fail(
            path, "replay sizes", f"must lie in 0..{size}, the largest being the rows stored ({size})"
        )
    for run_size, run_position in zip(sizes.tolist(), positions.tolist()):
        _check_ring(path, run_size, run_position, capacity)


def _check_history(path: Path, where: str, history: Any, episode: int) -> None:
    """A run's saved metrics rows: one per finished episode, in order."""
    if not isinstance(history, list) or len(history) != episode:
        raise _fail(path, f"{where} history", f"must be a list of {episode} episode rows")
    for j, row in enumerate(history):
        if (
            not isinstance(row, dict)
            or row.get("episode") != j
            or not isinstance(row.get("reason"), str)
            or not _int(row.get("steps"))
        ):
            raise _fail(path, f"{where} history[{j}]", f"is not the metrics row of episode {j}")


def _check_run(path: Path, where: str, state, saved: dict[str, Any], is_active: bool, obs_dim: int) -> None:
    cfg = state.config
    episode = saved.get("episode")
    if not _int(episode) or not 0 <= episode <= cfg.episodes:
        raise _fail(
            path,
            f"{where} episode",
            f"{episode!r} is outside 0..{cfg.episodes} (the run's episodes in run.yaml)",
        )
    if saved.get("finished") is not (episode >= cfg.episodes) or saved["finished"] is is_active:
        raise _fail(path, f"{where} finished", f"does not agree with episode {episode} of {cfg.episodes}")
    _check_history(path, where, saved.get("history"), episode)
    for key, low, high in (("epsilon", 0.0, 1.0), ("guidance_p", 0.0, 1.0)):
        value = saved.get(key)
        if not _number(value) or not low <= value <= high:
            raise _fail(path, f"{where} {key}", f"must be a number in [{low:g}, {high:g}], got {value!r}")
    for key in ("env_steps", "updates"):
        if not _int(saved.get(key)) or saved[key] < 0:
            raise _fail(path, f"{where} {key}", "must be a non-negative integer")
    if not _number(saved.get("ep_reward")):
        raise _fail(path, f"{where} ep_reward", "must be a finite number")
    losses = saved.get("ep_losses")
    if not isinstance(losses, list) or not all(_number(v) for v in losses):
        raise _fail(path, f"{where} ep_losses", "must be a list of finite numbers")
    sources = saved.get("ep_sources")
    if (
        not isinstance(sources, dict)
        or set(sources) != set(SOURCES)
        or not all(_int(v) and v >= 0 for v in sources.values())
    ):
        raise _fail(path, f"{where} ep_sources", f"must count {', '.join(SOURCES)}")
    obs = saved.get("obs")
    if not isinstance(obs, list) or len(obs) != obs_dim or not all(_number(v) for v in obs):
        raise _fail(path, f"{where} obs", f"must be {obs_dim} finite numbers (this run's observation)")
    maze = state.maze
    if state.family:
        index = saved.get("maze_index")
        if not _int(index) or not 0 <= index < len(state.family):
            raise _fail(path, f"{where} maze_index", f"must be in 0..{len(state.family) - 1}")
        maze = state.family[index]
    _check_env(path, f"{where} env", saved.get("env"), maze, cfg.max_steps, is_active)
    rows, cols = maze.rows, maze.cols
    trail = saved.get("path")
    if not isinstance(trail, list) or not all(_cell(c, rows, cols) for c in trail):
        raise _fail(path, f"{where} path", f"must be cells inside the {rows}x{cols} maze")


def _check_env(path: Path, where: str, env: Any, maze, max_steps: int, is_active: bool) -> None:
    if not isinstance(env, dict):
        raise _fail(path, where, "is missing")
    rows, cols = maze.rows, maze.cols
    agent = env.get("agent")
    if not _cell(agent, rows, cols):
        raise _fail(path, f"{where} agent", f"{agent!r} is not a cell of the {rows}x{cols} maze")
    if maze.walls[agent[0], agent[1]]:
        raise _fail(path, f"{where} agent", f"{agent!r} is a wall of the maze")
    cells = env.get("obstacle_cells")
    if (
        not isinstance(cells, list)
        or len(cells) != len(maze.obstacles)
        or not all(_cell(c, rows, cols) and not maze.walls[c[0], c[1]] for c in cells)
    ):
        raise _fail(
            path, f"{where} obstacle_cells", f"must be {len(maze.obstacles)} free cell(s) of the maze"
        )
    for key in ("patrol_index", "patrol_dir"):
        values = env.get(key)
        if (
            not isinstance(values, list)
            or len(values) != len(maze.obstacles)
            or not all(_int(v) for v in values)
        ):
            raise _fail(path, f"{where} {key}", f"must be {len(maze.obstacles)} integer(s)")
    ground = Ground(maze.walls, maze.goal)  # each obstacle's phase, one its motion can be in
    for i, (obstacle, index, direction) in enumerate(
        zip(maze.obstacles, env["patrol_index"], env["patrol_dir"])
    ):
        if not motion_for(ground, obstacle).phase_ok(index, direction):
            raise _fail(
                path,
                f"{where} patrol_index",
                f"obstacle {i}'s phase ({index}, {direction}) is not one its {obstacle.motion} can be in",
            )
    visits = env.get("visit_counts")
    if not isinstance(visits, list) or not all(
        isinstance(v, list) and len(v) == 3 and _cell(v[:2], rows, cols) and _int(v[2]) and v[2] >= 0
        for v in visits
    ):
        raise _fail(path, f"{where} visit_counts", "must be [row, col, count] entries inside the maze")
    steps = env.get("steps")
    if not _int(steps) or not 0 <= steps <= max_steps:
        raise _fail(path, f"{where} steps", f"must be an integer in 0..{max_steps}")
    if not isinstance(env.get("done"), bool) or (is_active and env["done"]):
        # an unfinished run's episode in progress cannot have ended: step() would refuse it
        raise _fail(path, f"{where} done", "an unfinished run's episode in progress has ended")
    if not isinstance(env.get("rng"), dict):
        raise _fail(path, f"{where} rng", "is not a generator state")
