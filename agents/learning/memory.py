"""How much memory a DQN-family training needs, estimated before anything is allocated.

Settings that each pass validation can still add up to more memory than the machine has
(``hidden=4096`` with ``batch_size=65536`` passed 8 GB resident within seconds), so the
commands add up the parts and refuse a run above a bound:

- network: the online and the target network, Adam's two moments and the gradients, five
  copies of the parameters (float32);
- replay: ``replay_size`` transitions of ``agents.learning.config.replay_bytes_per_transition`` bytes;
- batch: one gradient step's activations, an upper estimate of 32 floats per hidden unit per
  sample (pre- and post-activation, dropout mask and their gradients for three hidden layers;
  the online and the target network's forward on the next observations) plus the batch's
  observations.

Each part counts once per run of a stacked trainer. The bound is a quarter of this machine's
physical memory, or ``DDQNA_MAX_TRAIN_BYTES`` bytes when that variable is set.
"""

from __future__ import annotations

import os

from agents.errors import AgentError
from agents.learning.algorithms import is_dqn
from agents.learning.config import AgentConfig, replay_bytes_per_transition
from sim.env import observation_size

FLOAT_BYTES = 4
#: floats a gradient step keeps per hidden unit per sample (see the module docstring)
BATCH_FLOATS_PER_UNIT = 32
LIMIT_VARIABLE = "DDQNA_MAX_TRAIN_BYTES"


def obs_size(config: AgentConfig, shape: tuple[int, int] | None = None) -> int:
    """Observation length of the config's observation mode (``onehot`` needs the maze ``shape``;
    without it, its upper bound)."""
    return observation_size(config.obs, config.local_view, shape)


def training_bytes(config: AgentConfig, shape: tuple[int, int] | None = None) -> dict[str, int]:
    """The estimate for one run on a maze of ``shape``, by part (``network``, ``replay``,
    ``batch``) and ``total``."""
    obs, hidden = obs_size(config, shape), config.hidden
    params = obs * hidden + hidden + 2 * (hidden * hidden + hidden) + hidden * 8 + 8
    parts = {
        "network": 5 * params * FLOAT_BYTES,
        "replay": config.replay_size * replay_bytes_per_transition(config, shape),
        "batch": config.batch_size * (BATCH_FLOATS_PER_UNIT * hidden + 4 * obs + 32) * FLOAT_BYTES,
    }
    parts["total"] = sum(parts.values())
    return parts


def memory_bound() -> int:
    """The most bytes a training may need: ``DDQNA_MAX_TRAIN_BYTES``, else a quarter of RAM."""
    text = os.environ.get(LIMIT_VARIABLE, "").strip()
    if text:
        try:
            value = int(float(text))
        except ValueError:
            raise AgentError(f"{LIMIT_VARIABLE}={text!r}: give a number of bytes") from None
        if value <= 0:
            raise AgentError(f"{LIMIT_VARIABLE}={text!r}: give a positive number of bytes")
        return value
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") // 4
    except (ValueError, OSError, AttributeError):
        return 4 << 30  # no sysconf: assume a 16 GB machine


def _gb(value: int) -> str:
    return f"{value / 1e9:.2f} GB"


def check_training_memory(
    configs: list[AgentConfig],
    where: str = "",
    shapes: list[tuple[int, int]] | None = None,
) -> int:
    """Raise ``AgentError`` with the figures when training ``configs`` together (one stacked
    trainer; run k on a maze of ``shapes[k]``) would need more than :func:`memory_bound`;
    returns the estimate in bytes."""
    shapes = shapes or [None] * len(configs)
    dqn = [(c, shape) for c, shape in zip(configs, shapes) if is_dqn(c.algo)]
    if not dqn:
        return 0
    parts = {"network": 0, "replay": 0, "batch": 0, "total": 0}
    for config, shape in dqn:
        for key, value in training_bytes(config, shape).items():
            parts[key] += value
    bound = memory_bound()
    if parts["total"] > bound:
        runs = f" for {len(dqn)} stacked runs" if len(dqn) > 1 else ""
        raise AgentError(
            f"{where + ': ' if where else ''}training needs about {_gb(parts['total'])}{runs} (network and Adam {_gb(parts['network'])}, "
            f"replay {_gb(parts['replay'])}, batch {_gb(parts['batch'])}); the bound is {_gb(bound)} "
            f"(a quarter of this machine's memory, or {LIMIT_VARIABLE}): lower hidden, batch_size or replay_size"
        )
    return parts["total"]
