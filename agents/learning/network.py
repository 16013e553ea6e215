"""The Q network of paper Section 3.5, stacked over K independent runs.

Four linear layers with LeakyReLU and dropout between them, 8 outputs. The weights of K runs
live in one tensor per layer, shaped ``(K, fan_in, fan_out)``, so one ``torch.baddbmm`` per
layer evaluates all K networks at once: for networks this small the cost of a call is
overhead, not arithmetic, and batching the runs amortises it. With K = 1 this is an
ordinary MLP. Each run's initial weights come from its own seed, so they do not depend on K.
"""

from __future__ import annotations

import math
import sys

import numpy as np
import torch
import torch.nn.functional as F

LEAKY_SLOPE = 0.01


def layer_sizes(obs_dim: int, hidden: int, n_actions: int = 8) -> list[tuple[int, int]]:
    """(fan_in, fan_out) of the four layers."""
    return [(obs_dim, hidden), (hidden, hidden), (hidden, hidden), (hidden, n_actions)]


def init_run_params(obs_dim: int, hidden: int, seed: int, n_actions: int = 8) -> list[torch.Tensor]:
    """One run's weights and biases, initialised like ``nn.Linear`` from ``seed``.

    Returns ``[W1, b1, W2, b2, ...]`` with ``W`` shaped ``(fan_in, fan_out)`` and ``b`` ``(1, fan_out)``.
    """
    gen = torch.Generator().manual_seed(int(seed) % (2**63))
    params = []
    for fan_in, fan_out in layer_sizes(obs_dim, hidden, n_actions):
        bound = 1.0 / math.sqrt(fan_in)  # nn.Linear's kaiming_uniform(a=sqrt(5)) bound
        params.append((torch.rand(fan_in, fan_out, generator=gen) * 2 - 1) * bound)
        params.append((torch.rand(1, fan_out, generator=gen) * 2 - 1) * bound)
    return params


def stack_params(per_run: list[list[torch.Tensor]]) -> list[torch.Tensor]:
    """K runs' parameter lists -> one list of ``(K, ...)`` tensors."""
    return [torch.stack([run[i] for run in per_run]) for i in range(len(per_run[0]))]


def dropout_masks(
    rngs: list[np.random.Generator], shape: tuple[int, ...], p: float, count: int
) -> list[torch.Tensor]:
    """``count`` inverted-dropout masks (0 or 1/(1-p)) shaped ``(K, *shape)``, run k's slice
    drawn from ``rngs[k]``.

    Drawing one byte per unit from numpy is several times cheaper than torch's Bernoulli
    sampler at these sizes. Each run draws from its own generator, so a run's masks (and so
    its whole training) do not depend on which runs share its stack. The drop probability is
    rounded to a multiple of 1/256 (0.1 -> 26/256 = 0.1016).
    """
    threshold = int(round(p * 256))
    if threshold <= 0:
        return []
    per_mask = math.prod(shape)
    size = per_mask * count
    raw = np.empty((count, len(rngs), per_mask), dtype=np.uint8)
    for k, rng in enumerate(rngs):
        raw[:, k, :] = _random_bytes(rng, size).reshape(count, per_mask)
    raw = raw.reshape(count, len(rngs), *shape)
    scale = np.float32(256.0 / (256 - threshold))
    masks = (raw >= threshold).astype(np.float32) * scale
    return list(torch.from_numpy(masks).unbind(0))


def _random_bytes(rng: np.random.Generator, size: int) -> np.ndarray:
    """``rng.bytes(size)`` as a uint8 array. For a multiple of 8 bytes these are the raw 64-bit
    outputs of the bit generator, little-endian (tested equal to ``rng.bytes``), taken without
    ``Generator.integers``' Python-level overhead, which is a per-run cost of every update."""
    if size % 8 == 0 and sys.byteorder == "little":
        return rng.bit_generator.random_raw(size // 8).view(np.uint8)
    return np.frombuffer(rng.bytes(size), dtype=np.uint8)


def q_forward(
    params: list[torch.Tensor], x: torch.Tensor, masks: list[torch.Tensor] | None = None
) -> torch.Tensor:
    """Q values for ``x`` shaped ``(K, B, obs_dim)`` -> ``(K, B, n_actions)``.

    ``masks`` (from ``dropout_masks``, one per hidden layer) apply dropout during gradient
    updates; acting and target evaluation pass none, so dropout is off there.
    """
    h = x
    last = len(params) // 2 - 1
    for layer in range(last):
        h = torch.baddbmm(params[2 * layer + 1], h, params[2 * layer])
        h = F.leaky_relu(h, LEAKY_SLOPE)
        if masks:
            h = h * masks[layer]
    # The output layer is computed transposed, (W^T h^T)^T: MKL's batched gemm with only 8
    # output columns is a slow path (143 us against 42 us for K = 24, B = 32 here), and the
    # transposed views cost no copy. Each run's gemm is still its own, so a run's numbers do
    # not depend on its stack.
    weight, bias = params[2 * last], params[2 * last + 1]
    return torch.baddbmm(bias.mT, weight.mT, h.mT).mT
