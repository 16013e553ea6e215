"""A trained Q network as a test-time policy: argmax Q, epsilon 0, no A* (docs/algorithm.md, section 4).

Two test modes: ``greedy`` (the honest figure everywhere: dropout off, as ``model.eval()``
would leave it) and ``dropout`` (the network acts with its training dropout still on, as
PyTorch code that never calls ``model.eval()`` tests it; the masks come from a generator
seeded with the test seed, so a dropout test is as repeatable as a greedy one).
"""

from __future__ import annotations

import numpy as np
import torch

from agents.learning.ddqn import greedy_q_network
from agents.learning.network import dropout_masks, q_forward
from sim.moves import masked_argmax

#: The DQN family's test modes, the default first.
Q_TEST_MODES = ("greedy", "dropout")
#: The stream of the test seed that draws a dropout test's masks (training's masks use
#: stream 3, its moves 1 and 2, SB3's sampled test 5).
DROPOUT_TEST_STREAM = 6


class QPolicy:
    """Policy of a saved network (a ``model.pt`` tensor dict): argmax Q.

    ``use_mask``: argmax Q runs only over the moves the static maze allows from the env's
    agent cell (``AgentConfig.action_mask``; a boxed-in cell falls back to plain argmax).
    ``dropout`` > 0 (the ``dropout`` test mode): every forward pass drops hidden units with
    that probability, exactly as training's updates do, masks drawn from ``seed``.
    """

    def __init__(
        self, weights: dict[str, torch.Tensor], use_mask: bool = False, dropout: float = 0.0, seed: int = 0
    ):
        self.params = greedy_q_network(weights)
        self.obs_dim = int(self.params[0].shape[1])
        self.n_actions = int(self.params[-1].shape[2])
        self.use_mask = use_mask
        self.dropout = float(dropout)
        self.test_mode = "dropout" if self.dropout > 0 else "greedy"
        """What ``test.json`` records as the test's ``mode``."""
        self._mask_rng = np.random.default_rng([int(seed), DROPOUT_TEST_STREAM]) if self.dropout > 0 else None

    @classmethod
    def for_config(
        cls, weights: dict[str, torch.Tensor], config, mode: str = "greedy", seed: int = 0
    ) -> "QPolicy":
        """The test-time policy of a run trained with ``config`` (an ``AgentConfig``) in test
        ``mode`` (``greedy`` or ``dropout``: the config's training dropout left on, masks
        drawn from ``seed``)."""
        if mode not in Q_TEST_MODES:
            raise ValueError(f"test mode must be one of {', '.join(Q_TEST_MODES)}, got {mode!r}")
        dropout = config.dropout if mode == "dropout" else 0.0
        return cls(weights, use_mask=config.action_mask, dropout=dropout, seed=seed)

    def reset(self, env) -> None:
        """Nothing to reset: the policy is stateless (a dropout test's generator runs on)."""

    @torch.no_grad()
    def q_values(self, obs: np.ndarray) -> np.ndarray:
        """Q values for ``(B, obs_dim)`` observations -> ``(B, n_actions)`` (dropout applied
        in the ``dropout`` mode, one fresh set of masks per call)."""
        x = torch.from_numpy(np.asarray(obs, dtype=np.float32)).reshape(1, -1, self.obs_dim)
        masks = None
        if self._mask_rng is not None:
            hidden = int(self.params[0].shape[2])
            masks = dropout_masks(
                [self._mask_rng], (x.shape[1], hidden), self.dropout, len(self.params) // 2 - 1
            )
        return q_forward(self.params, x, masks)[0].numpy()

    def act(self, obs: np.ndarray, env=None) -> int:
        """argmax Q for one observation (over the allowed moves of ``env``'s agent cell, when masked)."""
        q = self.q_values(obs[None])[0]
        if self.use_mask:
            if env is None:
                raise ValueError("a masked policy needs the env to read the action mask from")
            return int(masked_argmax(q, env.action_mask()))
        return int(q.argmax())
