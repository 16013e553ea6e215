"""A preallocated ring-buffer replay memory for K runs at once (numpy, like SB3's buffers).

Every run stores one transition per trainer step (the runs move in lockstep). Each ring keeps
its own write position and size: they are equal for runs that started together, and differ
when runs start from carried memories of different fill (the paper's sequential protocol,
``agents.learning.carry``). ``sample`` draws each run's minibatch from its own generator, over
its own stored transitions, and returns ``(K, B, ...)`` arrays.

A transition is one float32 record ``[obs, next_obs, action, reward, terminated, next_mask]``
in a single ``(K, capacity, width)`` array: a minibatch is then one gather of B short rows per
run instead of six gathers over six large arrays (random reads across tens of MB are cache
misses, and the six of them were a tenth of a stacked step). Actions (0..7) and the 0/1 mask
are exact in float32, so what ``sample`` returns is bit for bit what was stored.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from sim.constants import N_ACTIONS

#: The stored fields, in checkpoint order.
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
        self.obs_dim = obs_dim
        d = obs_dim
        #: column slices of one record
        self._columns = {
            "obs": slice(0, d),
            "next_obs": slice(d, 2 * d),
            "actions": 2 * d,
            "rewards": 2 * d + 1,
            "terminated": 2 * d + 2,
            "next_mask": slice(2 * d + 3, 2 * d + 3 + N_ACTIONS),
        }
        self.records = np.zeros((n_runs, capacity, 2 * d + 3 + N_ACTIONS), dtype=np.float32)
        self.records[:, :, self._columns["next_mask"]] = 1.0
        self.positions = np.zeros(n_runs, dtype=np.int64)
        self.sizes = np.zeros(n_runs, dtype=np.int64)

    @property
    def size(self) -> int:
        """Transitions stored by the emptiest run (what the trainer waits on before learning)."""
        return int(self.sizes.min()) if self.n_runs else 0

    @property
    def position(self) -> int:
        """The shared write position of runs that started together (checkpoints hold only those)."""
        return int(self.positions[0]) if self.n_runs else 0

    @property
    def aligned(self) -> bool:
        """True when every run's ring is as full and at the same place (runs that started
        together; carried memories of other sizes are not): one write position serves them all."""
        return bool(np.all(self.positions == self.positions[0]) and np.all(self.sizes == self.sizes[0]))

    # Field views, shaped (K, capacity, ...), for readers of the stored memory.
    @property
    def obs(self) -> np.ndarray:
        """Stored observations ``(K, capacity, obs_dim)`` (a view)."""
        return self.records[:, :, self._columns["obs"]]

    @property
    def next_obs(self) -> np.ndarray:
        """Stored next observations ``(K, capacity, obs_dim)`` (a view)."""
        return self.records[:, :, self._columns["next_obs"]]

    @property
    def actions(self) -> np.ndarray:
        """Stored actions ``(K, capacity)`` as int64 (a copy)."""
        return self.records[:, :, self._columns["actions"]].astype(np.int64)

    @property
    def rewards(self) -> np.ndarray:
        """Stored rewards ``(K, capacity)`` (a view)."""
        return self.records[:, :, self._columns["rewards"]]

    @property
    def terminated(self) -> np.ndarray:
        """1.0 only for true terminal states; truncation (max_steps) keeps the bootstrap (a view)."""
        return self.records[:, :, self._columns["terminated"]]

    @property
    def next_mask(self) -> np.ndarray:
        """Stored next-state action masks ``(K, capacity, 8)`` as int8 (a copy)."""
        return self.records[:, :, self._columns["next_mask"]].astype(np.int8)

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
        aligned = self.aligned
        # one run-major row per run: a view of the shared slot, or a scratch row scattered after
        row = self.records[:, self.position] if aligned else np.empty_like(self.records[:, 0])
        cols = self._columns
        row[:, cols["obs"]] = obs
        row[:, cols["next_obs"]] = next_obs
        row[:, cols["actions"]] = actions
        row[:, cols["rewards"]] = rewards
        row[:, cols["terminated"]] = terminated
        row[:, cols["next_mask"]] = 1 if next_mask is None else next_mask
        if not aligned:
            self.records[np.arange(self.n_runs), self.positions] = row
        self.positions = (self.positions + 1) % self.capacity
        self.sizes = np.minimum(self.sizes + 1, self.capacity)

    def sample(self, rngs: list[np.random.Generator], batch_size: int) -> ReplaySample:
        """One minibatch per run, uniformly from its stored transitions, each from its own rng."""
        idx = np.empty((len(rngs), batch_size), dtype=np.int64)
        shape = (batch_size,)  # a tuple: Generator.integers takes twice as long for an int size (same draws)
        for k, rng in enumerate(rngs):
            idx[k] = rng.integers(int(self.sizes[k]), size=shape)
        rows = np.arange(self.n_runs)[:, None]
        batch = self.records[rows, idx]  # (K, B, width): one gather
        cols = self._columns
        return ReplaySample(
            np.ascontiguousarray(batch[:, :, cols["obs"]]),
            batch[:, :, cols["actions"]].astype(np.int64),
            np.ascontiguousarray(batch[:, :, cols["rewards"]]),
            np.ascontiguousarray(batch[:, :, cols["next_obs"]]),
            np.ascontiguousarray(batch[:, :, cols["terminated"]]),
            batch[:, :, cols["next_mask"]].astype(np.int8),
        )

    def keep(self, runs: list[int]) -> None:
        """Drop every run not in ``runs`` (indices into the current stack)."""
        self.records = self.records[runs]
        self.positions, self.sizes = self.positions[runs], self.sizes[runs]
        self.n_runs = len(runs)

    def run_memory(self, k: int) -> dict[str, np.ndarray | int]:
        """Run ``k``'s stored transitions (its filled records, write position and size), copied."""
        n = int(self.sizes[k])
        return {"records": self.records[k, :n].copy(), "position": int(self.positions[k]), "size": n}

    def set_run_memory(self, k: int, memory: dict[str, np.ndarray | int]) -> None:
        """Give run ``k`` a memory from ``run_memory`` (of a run with the same observation size)."""
        records = np.asarray(memory["records"], dtype=np.float32)
        n = int(memory["size"])
        if records.shape != (n, self.records.shape[2]) or n > self.capacity:
            raise ValueError(
                f"a carried replay of {records.shape} does not fit a ring of {self.capacity} x {self.records.shape[2]}"
            )
        self.records[k, :n] = records
        self.records[k, n:] = 0.0
        self.records[k, n:, self._columns["next_mask"]] = 1.0
        self.sizes[k] = n
        self.positions[k] = int(memory["position"]) % self.capacity

    def state_dict(self) -> dict[str, np.ndarray | int]:
        """Contents for a checkpoint (only the filled part), field by field.

        Runs that started together share one ``position`` and ``size``. Runs whose memories
        were carried from different earlier runs (a later stage of the sequential protocol)
        are saved as rows up to the fullest run's ``size`` plus each run's ``sizes`` and
        ``positions``; the rows past a run's own size are the empty rows it has."""
        n = int(self.sizes.max()) if self.n_runs else 0
        state: dict[str, np.ndarray | int] = {
            "obs": self.obs[:, :n].copy(),
            "next_obs": self.next_obs[:, :n].copy(),
            "actions": self.actions[:, :n],
            "rewards": self.rewards[:, :n].copy(),
            "terminated": self.terminated[:, :n].copy(),
            "next_mask": self.next_mask[:, :n],
            "size": n,
        }
        if self.aligned:
            state["position"] = self.position
        else:
            state["sizes"], state["positions"] = self.sizes.copy(), self.positions.copy()
        return state

    def load_state_dict(self, state: dict) -> None:
        """Restore from ``state_dict`` output."""
        n = int(state["size"])
        for name in REPLAY_FIELDS:
            if name in state:  # checkpoints from before the action mask have no next_mask: all allowed
                self.records[:, :n, self._columns[name]] = np.asarray(state[name])
        if "sizes" in state:
            self.sizes[:] = np.asarray(state["sizes"], dtype=np.int64)
            self.positions[:] = np.asarray(state["positions"], dtype=np.int64)
        else:
            self.sizes[:] = n
            self.positions[:] = int(state["position"])
