"""Packing a study's runs into jobs, the unit of work a backend runs.

The DQN-family runs that may share one stacked update (same algorithm and the same
``agents.learning.ddqn.SHARED_SETTINGS``) are cut, in grid order, into the fewest batches of at
most ``stack`` runs, with sizes as equal as possible; ``ppo`` / ``a2c`` runs are one job each.
Packing depends only on the config, never on the backend or the worker count, and a stacked
run's numbers depend on its batch (the dropout stream is seeded by the whole batch), so the
same config gives the same numbers on ``local`` and ``ray`` with any ``--workers``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from agents.errors import AgentError
from agents.learning.algorithms import algorithm
from agents.learning.ddqn import SHARED_SETTINGS
from agents.study.config import DEFAULT_STACK
from agents.study.plan import PlannedRun

#: rough seconds per env step of one job (a stacked batch or one SB3 run), on this machine
_STEP_COST = {"dqn": 2.2e-3, "sb3": 3.5e-4}


@dataclass
class Job:
    """The unit of work a backend runs: one stacked DQN batch or one SB3 run."""

    index: int
    kind: str
    """'dqn' (a stacked batch) or 'sb3'."""
    runs: list[PlannedRun]
    cost: float = 0.0
    """Rough seconds, only to start the longest jobs first."""
    chain: bool = False
    """The sequential protocol: ``runs`` are one stage (maze) of a chain's seeds."""
    after: int | None = None
    """The sequential protocol: the job of the chain's previous stage (this one starts from it)."""
    then: int | None = None
    """The sequential protocol: the job of the chain's next stage."""

    @property
    def algos(self) -> list[str]:
        """Algorithms in the job (one, as packed)."""
        return sorted({r.algo for r in self.runs})


def _stack_key(run: PlannedRun) -> tuple:
    # onehot observations are as long as the maze has cells: only same-sized mazes share a stack
    shape = run.maze.shape if run.config.obs == "onehot" else None
    return (run.algo, shape) + tuple(getattr(run.config, name) for name in SHARED_SETTINGS)


def _estimate(kind: str, runs: list[PlannedRun]) -> float:
    steps = max(r.config.episodes * min(algorithm(r.algo).steps_guess, r.config.max_steps) for r in runs)
    return steps * _STEP_COST[kind] * (1.0 + 0.1 * (len(runs) - 1))


def pack_chains(runs: list[PlannedRun], stack: int = DEFAULT_STACK) -> list[Job]:
    """The sequential protocol's jobs: a chain is one algorithm cell's batch of at most
    ``stack`` seeds (DQN family; one seed for SB3) going through the mazes in order, and each of
    its stages is a job that starts after the one before (``after`` / ``then``). A stage's cost
    is what is left of its chain, so the longest chains start first."""
    if stack < 1:
        raise AgentError(f"stack must be at least 1, got {stack}")
    chains: dict[tuple, list[PlannedRun]] = {}
    for run in runs:  # expand() lists them maze by maze, so each chain is in stage order
        chains.setdefault((run.algo, run.cell, run.seed), []).append(run)
    groups: dict[tuple, list[list[PlannedRun]]] = {}
    for (algo, cell, seed), chain in chains.items():
        groups.setdefault((algo, cell) if algorithm(algo).family == "dqn" else (algo, cell, seed), []).append(
            chain
        )
    batches: list[tuple[str, list[list[PlannedRun]]]] = []
    for members in groups.values():
        kind = algorithm(members[0][0].algo).family
        size = stack if kind == "dqn" else 1
        count = math.ceil(len(members) / size)
        for c in range(count):
            batches.append((kind, members[c * len(members) // count : (c + 1) * len(members) // count]))
    stage_costs = [
        [_estimate(kind, [chain[stage] for chain in batch]) for stage in range(len(batch[0]))]
        for kind, batch in batches
    ]
    order = sorted(range(len(batches)), key=lambda b: (-sum(stage_costs[b]), b))
    jobs: list[Job] = []
    for b in order:
        kind, batch = batches[b]
        for stage in range(len(batch[0])):
            index = len(jobs)
            jobs.append(
                Job(
                    index,
                    kind,
                    [chain[stage] for chain in batch],
                    sum(stage_costs[b][stage:]),
                    chain=True,
                    after=index - 1 if stage else None,
                    then=index + 1 if stage + 1 < len(batch[0]) else None,
                )
            )
    return jobs


def pack(runs: list[PlannedRun], stack: int = DEFAULT_STACK) -> list[Job]:
    """Cut the runs into jobs: stackable DQN-family runs in balanced batches of at most
    ``stack``, SB3 runs one per job; longest estimated jobs first (then grid order). Runs of
    the sequential protocol go by chains (``pack_chains``)."""
    if any(run.started_from for run in runs):
        return pack_chains(runs, stack)
    if stack < 1:
        raise AgentError(f"stack must be at least 1, got {stack}")
    groups: dict[tuple, list[PlannedRun]] = {}
    jobs: list[tuple[str, list[PlannedRun]]] = []
    for run in runs:
        if algorithm(run.algo).family == "dqn":
            groups.setdefault(_stack_key(run), []).append(run)
        else:
            jobs.append(("sb3", [run]))
    dqn_jobs: list[tuple[str, list[PlannedRun]]] = []
    for members in groups.values():
        count = math.ceil(len(members) / stack)
        for c in range(count):
            dqn_jobs.append(("dqn", members[c * len(members) // count : (c + 1) * len(members) // count]))
    ordered = dqn_jobs + jobs
    costed = [(kind, members, _estimate(kind, members)) for kind, members in ordered]
    order = sorted(range(len(costed)), key=lambda i: (-costed[i][2], i))
    return [Job(n, costed[i][0], costed[i][1], costed[i][2]) for n, i in enumerate(order)]
