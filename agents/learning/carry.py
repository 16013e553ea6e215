"""The paper's sequential protocol (Section 4.1): one agent through the mazes in turn.

"For each training environment, a new environment is initialized, and the agent's current
environment is set to this new environment. The epsilon value [...] is initially set to the
starting value (1.0)." One agent object is kept, so what it learnt on maze k — its online and
target networks, Adam's state and its replay memory — is where it starts on maze k + 1, with
epsilon (and p) reset. A :class:`Carry` is that state for one run; ``Trainer(starts=...)``
starts a run from one, each part taken only when its ``carry_*`` setting says so
(``AgentConfig.carry_target``, ``carry_optimizer``, ``carry_replay``; the online weights are
always carried).

A finished run's carry is written beside its weights as ``carry.pt`` (tensors and plain data
only, read back with ``weights_only=True``), so ``train MAZE --init-from RUN`` can go on from
any run folder that has one, and from a plain ``model.pt`` with the weights alone
(``agents.runs.folder.load_run_carry``).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch

from agents.errors import AgentError
from agents.learning.ddqn import greedy_q_network
from infra.fileio import open_input
from infra.tensorfile import load_tensors, save_tensors

CARRY_NAME = "carry.pt"
CARRY_FORMAT = "ddqna-carry/1"


@dataclass
class Carry:
    """What one DQN-family run hands on to its next maze."""

    source: str
    """The run it came from (its folder name), recorded in the next run's ``run.yaml``."""
    network: dict[str, Any]
    """``StackedDoubleDQN.run_state`` output: params, target, Adam moments and step."""
    replay: dict[str, Any] | None
    """``StackedReplayBuffer.run_memory`` output, or None (weights only)."""

    @classmethod
    def from_weights(cls, source: str, weights: dict[str, torch.Tensor]) -> "Carry":
        """A carry of the online weights alone (a ``model.pt``): target = online, fresh Adam and replay."""
        params = [p[0] for p in greedy_q_network(weights)]
        network = {"params": params, "target": params, "exp_avg": None, "exp_avg_sq": None, "adam_step": None}
        return cls(source=source, network=network, replay=None)

    def to_data(self) -> dict[str, Any]:
        """Tensors and plain data for ``torch.save``."""
        replay = None
        if self.replay is not None:
            replay = {
                "records": torch.from_numpy(np.ascontiguousarray(self.replay["records"])),
                "position": int(self.replay["position"]),
                "size": int(self.replay["size"]),
            }
        return {"format": CARRY_FORMAT, "source": self.source, "network": self.network, "replay": replay}

    @classmethod
    def from_data(cls, data: Any, path: Path) -> "Carry":
        """Check and rebuild ``to_data`` output read from ``path`` (``AgentError`` when it is not one)."""
        if not isinstance(data, dict) or data.get("format") != CARRY_FORMAT:
            raise AgentError(f"{path}: not a carry file ({CARRY_FORMAT})")
        network = data.get("network")
        if not isinstance(network, dict) or not _tensor_list(network.get("params")):
            raise AgentError(f"{path}: holds no network weights; the file is damaged")
        for key in ("target", "exp_avg", "exp_avg_sq"):
            value = network.get(key)
            if value is not None and (
                not _tensor_list(value) or [t.shape for t in value] != [t.shape for t in network["params"]]
            ):
                raise AgentError(f"{path}: its {key} does not match its weights; the file is damaged")
        # Only the weights must be finite: a diverging run's Adam moments overflow float32 (a
        # DDQN run on env-01 ended with 46 infinite entries in exp_avg_sq), and that is the
        # agent's state to carry on with, as one agent object would, not damage.
        for key in ("params", "target"):
            if network.get(key) is not None and not all(torch.isfinite(t).all() for t in network[key]):
                raise AgentError(f"{path}: its {key} holds NaN or infinite values; the file is damaged")
        replay = data.get("replay")
        if replay is not None:
            records = replay.get("records") if isinstance(replay, dict) else None
            size, position = (
                (replay.get("size"), replay.get("position")) if isinstance(replay, dict) else (0, 0)
            )
            if (
                not isinstance(records, torch.Tensor)
                or records.ndim != 2
                or not isinstance(size, int)
                or not isinstance(position, int)
                or records.shape[0] != size
                or not 0 <= position <= max(size, 1)
                or not torch.isfinite(records).all()
            ):
                raise AgentError(f"{path}: its replay memory is inconsistent; the file is damaged")
            replay = {"records": records.numpy(), "position": position, "size": size}
        return cls(source=str(data.get("source", "")), network=network, replay=replay)


def _tensor_list(value: Any) -> bool:
    return isinstance(value, list) and bool(value) and all(isinstance(t, torch.Tensor) for t in value)


def save_carry(folder: Path, carry: Carry) -> Path:
    """Write ``folder/carry.pt`` atomically."""
    path = Path(folder) / CARRY_NAME
    data = carry.to_data()
    save_tensors(path, data)
    return path


def read_carry_file(path: Path) -> Carry:
    """Read and check a ``carry.pt`` (``weights_only=True``); ``AgentError`` when it is not one."""
    try:
        with open_input(path) as handle:
            data = load_tensors(handle)
    except OSError as exc:
        raise AgentError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    except Exception as exc:
        first = str(exc).splitlines()[0][:120] if str(exc) else type(exc).__name__
        raise AgentError(f"{path}: damaged or not a carry file ({first})") from None
    return Carry.from_data(data, path)
