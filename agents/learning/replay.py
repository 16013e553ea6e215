"""A preallocated ring-buffer replay memory for K runs at once (numpy, like SB3's buffers).

Every run stores one transition per trainer step (the runs move in lockstep), so all K rings
share one write position and one size. ``sample`` draws each run's minibatch from its own
generator and returns ``(K, B, ...)`` arrays.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from sim.constants import N_ACTIONS

#: The stored arrays, one ``(K, capacity, ...)`` array each.
REPLAY_FIELDS = ("obs", "next_obs", "actions", "rewards", "terminated", "next_mask")


class ReplaySample(NamedTuple):
    """A minibatch for K runs: each field shaped ``(K, B, ...)``."""

    obs: np.ndarray
    actions: np.ndarray
    rewards: np.ndarray
    next_obs: np.ndarray
    terminated: np.ndarray
    next_mask: np.ndarray | None = None
    """int8 ``(K, B, 8)``: the moves the static maze allows from the next state's cell (None: all)."""


class StackedReplayBuffer:
    """Replay memory for K runs with capacity ``capacity`` transitions each."""

    def __init__(self, n_runs: int, capacity: int, obs_dim: int):
        self.n_runs = n_runs
        self.capacity = capacity
        self.obs = np.zeros((n_runs, capacity, obs_dim), dtype=np.float32)
        self.next_obs = np.zeros((n_runs, capacity, obs_dim), dtype=np.float32)
        self.actions = np.zeros((n_runs, capacity), dtype=np.int64)
        self.rewards = np.zeros((n_runs, capacity), dtype=np.float32)
        #: 1.0 only for true terminal states; truncation (max_steps) keeps the bootstrap
        self.terminated = np.zeros((n_runs, capacity), dtype=np.float32)
        self.next_mask = np.ones((n_runs, capacity, N_ACTIONS), dtype=np.int8)
        self.position = 0
        self.size = 0

    def add(
        self,
        obs: np.ndarray,
        actions: np.ndarray,
        rewards: np.ndarray,
        next_obs: np.ndarray,
        terminated: np.ndarray,
        next_mask: np.ndarray | None = None,
    ) -> None:
        """Store one transition for every run (arrays shaped ``(K, ...)``; no ``next_mask``: all moves allowed)."""
        i = self.position
        self.obs[:, i] = obs
        self.actions[:, i] = actions
        self.rewards[:, i] = rewards
        self.next_obs[:, i] = next_obs
        self.terminated[:, i] = terminated
        self.next_mask[:, i] = 1 if next_mask is None else next_mask
        self.position = (i + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)

    def sample(self, rngs: list[np.random.Generator], batch_size: int) -> ReplaySample:
        """One minibatch per run, uniformly from its stored transitions, each from its own rng."""
        idx = np.empty((len(rngs), batch_size), dtype=np.int64)
        shape = (batch_size,)  # a tuple: Generator.integers takes twice as long for an int size (same draws)
        for k, rng in enumerate(rngs):
            idx[k] = rng.integers(self.size, size=shape)
        rows = np.arange(self.n_runs)[:, None]
        return ReplaySample(
            self.obs[rows, idx],
            self.actions[rows, idx],
            self.rewards[rows, idx],
            self.next_obs[rows, idx],
            self.terminated[rows, idx],
            self.next_mask[rows, idx],
        )

    def keep(self, runs: list[int]) -> None:
        """Drop every run not in ``runs`` (indices into the current stack)."""
        for name in REPLAY_FIELDS:
            setattr(self, name, getattr(self, name)[runs])
        self.n_runs = len(runs)

    def state_dict(self) -> dict[str, np.ndarray | int]:
        """Contents for a checkpoint (only the filled part)."""
        n = self.size
        return {
            "obs": self.obs[:, :n],
            "next_obs": self.next_obs[:, :n],
            "actions": self.actions[:, :n],
            "rewards": self.rewards[:, :n],
            "terminated": self.terminated[:, :n],
            "next_mask": self.next_mask[:, :n],
            "position": self.position,
            "size": self.size,
        }

    def load_state_dict(self, state: dict) -> None:
        """Restore from ``state_dict`` output."""
        n = int(state["size"])
        for name in REPLAY_FIELDS:
            if name in state:  # checkpoints from before the action mask have no next_mask: all allowed
                getattr(self, name)[:, :n] = np.asarray(state[name])
        self.size = n
        self.position = int(state["position"])
