"""Finished runs tested again in a test mode their study asks for and they lack.

A study that gains ``test_modes: [dropout]`` after some of its runs finished does not train
them again: each finished DQN-family run's saved network (``model.pt``) is tested in the new
mode, with the run's own test seed and episode count, into ``test_dropout.json`` — the file a
run trained in this study would have had. The greedy test and everything trained stay as they are.
"""

from __future__ import annotations

import time
from typing import Callable

from agents.errors import AgentError
from agents.learning.algorithms import is_dqn
from agents.runs.evaluate import evaluate
from agents.runs.folder import load_run, write_json
from agents.runs.jobs import EXTRA_TEST_FILES
from agents.study.plan import PlannedRun


def missing_tests(run: PlannedRun) -> list[str]:
    """The test modes ``run``'s study asks for that its folder does not hold (DQN-family runs
    trained with dropout only: without dropout the dropout test is the greedy one)."""
    if not is_dqn(run.algo) or run.config.dropout <= 0:
        return []
    return [mode for mode in run.test_modes if not (run.out_dir / EXTRA_TEST_FILES[mode]).is_file()]


def retest_finished(
    runs: list[PlannedRun], finished: set[str], log: Callable[[str], None] | None = None
) -> list[str]:
    """Test every finished run of ``runs`` in the modes it lacks, from its ``model.pt``; returns
    their names. A run whose network cannot be read is left out of ``finished`` (it trains again)."""
    done: list[str] = []
    started = time.perf_counter()
    for run in runs:
        if run.name not in finished:
            continue
        modes = missing_tests(run)
        if not modes:
            continue
        try:
            loaded = load_run(run.out_dir)
        except AgentError as exc:
            finished.discard(run.name)
            if log is not None:
                log(f"{exc}; that run trains again")
            continue
        for mode in modes:
            result = evaluate(
                loaded.policy(run.maze, mode, run.seed),
                run.maze,
                episodes=run.test_episodes,
                seed=run.seed,
                algo=run.algo,
                options=run.config.env(),
                record_paths=False,
            )
            write_json(run.out_dir / EXTRA_TEST_FILES[mode], result.summary)
        done.append(run.name)
    if done and log is not None:
        log(
            f"tested {len(done)} finished runs again in the study's other test modes ({time.perf_counter() - started:.0f} s)"
        )
    return done
