"""A trained Q network as a test-time policy: argmax Q, epsilon 0, no A* (docs/algorithm.md, section 4)."""

from __future__ import annotations

import numpy as np
import torch

from agents.learning.ddqn import greedy_q_network
from agents.learning.network import q_forward
from sim.moves import masked_argmax


class QPolicy:
    """Greedy policy of a saved network (a ``model.pt`` tensor dict).

    ``use_mask``: argmax Q runs only over the moves the static maze allows from the env's
    agent cell (``AgentConfig.action_mask``; a boxed-in cell falls back to plain argmax).
    """

    def __init__(self, weights: dict[str, torch.Tensor], use_mask: bool = False):
        self.params = greedy_q_network(weights)
        self.obs_dim = int(self.params[0].shape[1])
        self.n_actions = int(self.params[-1].shape[2])
        self.use_mask = use_mask

    @classmethod
    def for_config(cls, weights: dict[str, torch.Tensor], config) -> "QPolicy":
        """The test-time policy of a run trained with ``config`` (an ``AgentConfig``)."""
        return cls(weights, use_mask=config.action_mask)

    def reset(self, env) -> None:
        """Nothing to reset: the policy is stateless."""

    @torch.no_grad()
    def q_values(self, obs: np.ndarray) -> np.ndarray:
        """Q values for ``(B, obs_dim)`` observations -> ``(B, n_actions)``."""
        x = torch.from_numpy(np.asarray(obs, dtype=np.float32)).reshape(1, -1, self.obs_dim)
        return q_forward(self.params, x)[0].numpy()

    def act(self, obs: np.ndarray, env=None) -> int:
        """argmax Q for one observation (over the allowed moves of ``env``'s agent cell, when masked)."""
        q = self.q_values(obs[None])[0]
        if self.use_mask:
            if env is None:
                raise ValueError("a masked policy needs the env to read the action mask from")
            return int(masked_argmax(q, env.action_mask()))
        return int(q.argmax())
