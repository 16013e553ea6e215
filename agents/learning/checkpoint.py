"""Checkpoints of a DQN-family ``Trainer``: everything needed to continue bit for bit.

One file, ``checkpoint/checkpoint.pt``, written atomically, holds the stacked weights, target
weights, Adam state and replay contents as tensors, plus a JSON string with the rest: each
run's epsilon, episode counter, metrics rows, the episode in progress, the env's state and
every random generator's state. It is read with ``torch.load(..., weights_only=True)`` like
every other weights file, so a checkpoint cannot run code either.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import torch

from agents.errors import AgentError
from agents.learning.carry import Carry
from agents.learning.checkpoint_check import stack_slots, validate_checkpoint
from agents.learning.trainer import Trainer
from infra.fileio import NotAFileError, open_input
from infra.tensorfile import load_tensors, save_tensors

CHECKPOINT_FORMAT = "ddqna-checkpoint/1"
CHECKPOINT_NAME = "checkpoint.pt"
#: the key of the checkpoint's content digest (``content_digest``)
DIGEST_KEY = "digest"


def trainer_state(
    trainer: Trainer, fingerprints: list[str] | None = None, wall_seconds: list[float] | None = None
) -> dict[str, Any]:
    """The trainer as tensors plus one JSON string (see module docstring); ``fingerprints``
    (``agents.runs.folder.run_fingerprint`` of each run) and ``wall_seconds`` (each run's
    training time so far, every part of it) go into the JSON."""
    runs = []
    for state in trainer.runs:
        runs.append(
            {
                "seed": state.seed,
                "episode": state.episode,
                "epsilon": state.epsilon,
                "finished": state.finished,
                "guidance_p": state.guidance_p,
                "history": state.history,
                "path": [list(c) for c in state.path],
                "ep_reward": state.ep_reward,
                "ep_losses": state.ep_losses,
                "ep_sources": state.ep_sources,
                "env_steps": state.env_steps,
                "updates": state.updates,
                "obs": state.obs.tolist(),
                "rng": state.rng.bit_generator.state,
                "replay_rng": state.replay_rng.bit_generator.state,
                "env": state.env.get_state(),
                "maze_index": state.maze_index,
                "family_rng": state.family_rng.bit_generator.state if state.family_rng is not None else None,
            }
        )
    meta = {
        "format": CHECKPOINT_FORMAT,
        "active": trainer.active,
        "total_steps": trainer.total_steps,
        "dropout_rngs": [rng.bit_generator.state for rng in trainer.learner.dropout_rngs],
        "runs": runs,
    }
    if fingerprints is not None:
        meta["fingerprints"] = list(fingerprints)
    if wall_seconds is not None:
        meta["wall_seconds"] = [float(w) for w in wall_seconds]
    replay = trainer.replay.state_dict()
    tensors: dict[str, Any] = {
        "meta": json.dumps(meta),
        "learner": trainer.learner.state_dict(),
        "replay": {
            k: (torch.from_numpy(np.ascontiguousarray(v)) if isinstance(v, np.ndarray) else v)
            for k, v in replay.items()
        },
        "final_weights": {
            str(i): s.final_weights for i, s in enumerate(trainer.runs) if s.final_weights is not None
        },
        # a finished run has left the stack: what it hands on to its next maze is kept only here
        "carries": {str(i): s.carry.to_data() for i, s in enumerate(trainer.runs) if s.carry is not None},
    }
    return tensors


def save_checkpoint(
    trainer: Trainer,
    folder: Path,
    *,
    fingerprints: list[str] | None = None,
    wall_seconds: list[float] | None = None,
) -> Path:
    """Write ``folder/checkpoint.pt`` atomically; returns its path."""
    path = Path(folder) / CHECKPOINT_NAME
    state = trainer_state(trainer, fingerprints, wall_seconds)
    state[DIGEST_KEY] = content_digest(state)
    save_tensors(path, state)
    return path


def content_digest(state: dict[str, Any]) -> str:
    """The sha256 of a checkpoint's contents (its JSON and every tensor, in a fixed order),
    stored beside them: a study's kept job refuses a checkpoint whose digest differs, so an
    edit that passes every range check (an epsilon of 0.0123, one bit of a generator state)
    is not trained on as if the program had written it."""
    import hashlib

    digest = hashlib.sha256()

    def feed(value: Any) -> None:
        if isinstance(value, torch.Tensor):
            tensor = value.detach().cpu().contiguous()
            digest.update(f"T{tensor.dtype}{tuple(tensor.shape)}".encode())
            digest.update(tensor.numpy().tobytes() if tensor.numel() else b"")
        elif isinstance(value, dict):
            digest.update(b"{")
            for key in sorted(value, key=str):
                if key != DIGEST_KEY:
                    digest.update(repr(key).encode())
                    feed(value[key])
            digest.update(b"}")
        elif isinstance(value, (list, tuple)):
            digest.update(b"[")
            for item in value:
                feed(item)
            digest.update(b"]")
        else:
            digest.update(repr(value).encode())

    feed(state)
    return digest.hexdigest()


def load_checkpoint(
    trainer: Trainer, folder: Path, fingerprints: list[str] | None = None, *, check_digest: bool = False
) -> list[float]:
    """Restore ``trainer`` (built with the same mazes, configs and seeds) from ``folder``;
    returns each run's training seconds before this checkpoint (0 for older checkpoints).

    With ``fingerprints`` (each run's, from its ``run.yaml`` now), a checkpoint made for
    another maze or other settings is refused: ``run.yaml`` was edited after training began.
    ``check_digest``: a checkpoint whose content digest differs from its contents is refused
    too (one written before digests were recorded has none and is not)."""
    path = Path(folder) / CHECKPOINT_NAME
    try:
        handle = open_input(path)
    except FileNotFoundError:
        raise AgentError(f"{path}: missing; this run has no checkpoint to resume from") from None
    except NotAFileError as exc:
        raise AgentError(
            f"{path}: is {exc.kind}, not a checkpoint; delete it to train from scratch"
        ) from None
    except OSError as exc:
        raise AgentError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    try:
        with handle:
            data = load_tensors(handle)
        meta = json.loads(data["meta"])
    except Exception as exc:
        raise AgentError(
            f"{path}: damaged or not a checkpoint ({str(exc).splitlines()[0][:120] if str(exc) else type(exc).__name__})"
        ) from None
    if check_digest and isinstance(data, dict) and DIGEST_KEY in data:
        if data[DIGEST_KEY] != content_digest(data):
            raise AgentError(
                f"{path}: its contents were changed after it was written (their digest differs); "
                "not trained on"
            )
    saved = meta.get("fingerprints") if isinstance(meta, dict) else None
    if fingerprints is not None and saved is not None and list(saved) != list(fingerprints):
        raise AgentError(
            f"{path}: was made for another maze or other settings than {Path(folder).parent / 'run.yaml'} "
            "holds now (edited after training began); restore run.yaml, or train from the start with "
            f"python main.py train --resume {Path(folder).parent} --restart"
        )
    try:  # a checkpoint of another run (or with damaged contents) was a traceback
        _restore(trainer, path, data, meta)
    except AgentError:
        raise
    except Exception as exc:
        detail = str(exc).splitlines()[0][:120] if str(exc) else ""
        raise AgentError(
            f"{path}: does not fit this run or is damaged ({type(exc).__name__}{': ' + detail if detail else ''}); delete the checkpoint folder to train from scratch"
        ) from None
    return [float(w) for w in meta.get("wall_seconds") or [0.0] * len(trainer.runs)]


def _restore(trainer: Trainer, path: Path, data: Any, meta: Any) -> None:
    """Load a read checkpoint into ``trainer``; ``load_checkpoint`` turns any failure into ``AgentError``."""
    if (
        not isinstance(meta, dict)
        or meta.get("format") != CHECKPOINT_FORMAT
        or len(meta.get("runs", [])) != len(trainer.runs)
    ):
        raise AgentError(f"{path}: not a checkpoint of this run (format or run count differs)")
    validate_checkpoint(trainer, path, data, meta)  # before anything of the trainer changes
    active = [int(i) for i in meta["active"]]
    # A finished run of a one-run trainer is still in the stack (it may train on): load it too.
    # The stack of a finished larger trainer holds the runs that finished last, whose indices
    # the checkpoint does not keep; their final weights are what they are read back for.
    stacked = bool(active) or stack_slots(meta) == len(trainer.runs)
    if active != list(range(len(trainer.runs))):
        # Finished runs left the stack: shrink the fresh trainer the same way before loading.
        if active:
            trainer.learner.keep(active)
            trainer.replay.keep(active)
        trainer.active = active
    if stacked:
        # load_state_dict does not compare shapes, so another run's checkpoint failed later, mid-training
        fresh, saved = trainer.learner.state_dict(), data["learner"]
        if [tuple(t.shape) for t in saved["params"] + saved["target"]] != [
            tuple(t.shape) for t in fresh["params"] + fresh["target"]
        ]:
            raise AgentError(
                f"{path}: its network shapes differ from this run's settings (hidden, obs); not a checkpoint of this run"
            )
        trainer.learner.load_state_dict(data["learner"])
        replay = {k: (v.numpy() if isinstance(v, torch.Tensor) else v) for k, v in data["replay"].items()}
        trainer.replay.load_state_dict(replay)
        for rng, state in zip(trainer.learner.dropout_rngs, meta["dropout_rngs"]):
            rng.bit_generator.state = state
    trainer.total_steps = int(meta["total_steps"])
    for i, (state, saved) in enumerate(zip(trainer.runs, meta["runs"])):
        if saved["seed"] != state.seed:
            raise AgentError(
                f"{path}: the checkpoint's seed {saved['seed']} is not the run's seed {state.seed}"
            )
        state.episode, state.epsilon, state.finished = saved["episode"], saved["epsilon"], saved["finished"]
        state.guidance_p, state.history = saved["guidance_p"], saved["history"]
        state.path = [tuple(c) for c in saved["path"]]
        state.ep_reward, state.ep_losses, state.ep_sources = (
            saved["ep_reward"],
            saved["ep_losses"],
            saved["ep_sources"],
        )
        state.env_steps, state.updates = saved["env_steps"], saved["updates"]
        state.obs = np.asarray(saved["obs"], dtype=np.float32)
        state.rng.bit_generator.state = saved["rng"]
        state.replay_rng.bit_generator.state = saved["replay_rng"]
        if state.family:
            state.maze_index = saved["maze_index"]
            state.maze = state.family[state.maze_index]
            state.env.set_maze(state.maze)
            state.family_rng.bit_generator.state = saved["family_rng"]
        state.env.set_state(saved["env"])
        final = data["final_weights"].get(str(i))
        state.final_weights = final
        carry = data.get("carries", {}).get(str(i))
        state.carry = Carry.from_data(carry, path) if carry is not None else None
        if trainer.keep_carries and state.finished and state.carry is None:
            raise AgentError(
                f"{path}: holds no carry of run {i}, which had finished (a checkpoint written before "
                "finished runs' carries were kept); the run cannot hand on to its next maze from it"
            )
