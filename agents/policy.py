"""A trained Q network as a test-time policy: argmax Q, epsilon 0, no A* (DESIGN section 7)."""
from __future__ import annotations

import numpy as np
import torch

from agents.ddqn import greedy_q_network
from agents.network import q_forward


class QPolicy:
    """Greedy policy of a saved network (a ``model.pt`` tensor dict)."""

    def __init__(self, weights: dict[str, torch.Tensor]):
        self.params = greedy_q_network(weights)
        self.obs_dim = int(self.params[0].shape[1])
        self.n_actions = int(self.params[-1].shape[2])

    def reset(self, env) -> None:
        """Nothing to reset: the policy is stateless."""

    @torch.no_grad()
    def q_values(self, obs: np.ndarray) -> np.ndarray:
        """Q values for ``(B, obs_dim)`` observations -> ``(B, n_actions)``."""
        x = torch.from_numpy(np.asarray(obs, dtype=np.float32)).reshape(1, -1, self.obs_dim)
        return q_forward(self.params, x)[0].numpy()

    def act(self, obs: np.ndarray, env=None) -> int:
        """argmax Q for one observation."""
        return int(self.q_values(obs[None])[0].argmax())
