"""A trained Q network as a test-time policy: argmax Q, epsilon 0, no A* (DESIGN section 7)."""
from __future__ import annotations

import numpy as np
import torch

from agents.ddqn import greedy_q_network
from agents.network import q_forward
from sim.env import blocked_moves


class QPolicy:
    """Greedy policy of a saved network (a ``model.pt`` tensor dict).

    ``shield_view``, when set, is the local window side of a shielded run: argmax Q then
    skips the moves the observation shows to collide (all eight blocked: plain argmax).
    """

    def __init__(self, weights: dict[str, torch.Tensor], shield_view: int | None = None):
        self.params = greedy_q_network(weights)
        self.obs_dim = int(self.params[0].shape[1])
        self.n_actions = int(self.params[-1].shape[2])
        self.shield_view = shield_view

    @classmethod
    def for_config(cls, weights: dict[str, torch.Tensor], config) -> "QPolicy":
        """The test-time policy of a run trained with ``config`` (an ``AgentConfig``)."""
        return cls(weights, shield_view=config.local_view if config.shield else None)

    def reset(self, env) -> None:
        """Nothing to reset: the policy is stateless."""

    @torch.no_grad()
    def q_values(self, obs: np.ndarray) -> np.ndarray:
        """Q values for ``(B, obs_dim)`` observations -> ``(B, n_actions)``."""
        x = torch.from_numpy(np.asarray(obs, dtype=np.float32)).reshape(1, -1, self.obs_dim)
        return q_forward(self.params, x)[0].numpy()

    def act(self, obs: np.ndarray, env=None) -> int:
        """argmax Q for one observation (over the free moves, when shielded)."""
        q = self.q_values(obs[None])[0]
        if self.shield_view is not None:
            q = shielded(q, blocked_moves(obs, self.shield_view))
        return int(q.argmax())


def shielded(q: np.ndarray, blocked: np.ndarray) -> np.ndarray:
    """``q`` with blocked moves set to -inf, row by row; a row with every move blocked is kept
    as it is (the agent is boxed in: any move collides)."""
    keep_all = blocked.all(-1, keepdims=True)
    return np.where(blocked & ~keep_all, -np.inf, q)
