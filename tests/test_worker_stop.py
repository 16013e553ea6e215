"""Stopping a study's pool workers: none outlives the driver's stop, so its exit never hangs.

A pool worker whose training took the driver's SIGTERM as a request went back to the pool's
queue and waited there for ever on a lock that a terminated sibling held; the driver's exit,
which joins every worker, hung with it (about one Ctrl+C in ten with two workers)."""

from __future__ import annotations

import multiprocessing
import signal
import time

import agents.study.backends as backends
from agents.runs import interrupts


def _stopped_by_a_signal(payload, queue):
    raise interrupts.Interrupted("interrupted (SIGTERM)")


def _pool_job_stopped_by_a_signal():
    backends.execute_job = _stopped_by_a_signal  # a fork child: the parent's module is untouched
    backends.execute_pool_job({"job": 0}, None)


def test_a_pool_job_stopped_by_a_signal_ends_its_worker():
    process = multiprocessing.get_context("fork").Process(target=_pool_job_stopped_by_a_signal, daemon=True)
    process.start()
    process.join(timeout=30)
    assert process.exitcode == backends.EXIT_SIGTERM


def _ignore_sigterm_and_wait(ready):
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    ready.set()
    while True:
        time.sleep(0.05)


def test_a_worker_that_outlives_sigterm_is_killed():
    context = multiprocessing.get_context("fork")
    ready = context.Event()
    process = context.Process(target=_ignore_sigterm_and_wait, args=(ready,), daemon=True)
    process.start()
    try:
        assert ready.wait(timeout=30)
        backends.stop_workers([process], grace_seconds=0.5)
        assert not process.is_alive()
        assert process.exitcode == -signal.SIGKILL
    finally:
        process.kill()  # it ignores SIGTERM: left alive, it would hang this test's exit
        process.join()


def test_a_job_that_finishes_is_returned_as_it_is(monkeypatch):
    monkeypatch.setattr(backends, "execute_job", lambda payload, queue: {"job": payload["job"], "runs": []})
    assert backends.execute_pool_job({"job": 3}) == {"job": 3, "runs": []}


def test_workers_start_from_a_preloaded_fork_server_unless_the_temp_folder_is_too_long(monkeypatch):
    """The fork server's socket lives in the temp folder: a TMPDIR too long for a socket path
    gets spawned workers (a study there failed with "AF_UNIX path too long")."""
    import tempfile

    from agents.study.backends import PRELOAD, worker_context

    monkeypatch.setattr(tempfile, "gettempdir", lambda: "/tmp")
    context = worker_context()
    assert context.get_start_method() == "forkserver" and "agents.runs.jobs" in PRELOAD
    monkeypatch.setattr(tempfile, "gettempdir", lambda: "/tmp/" + "x" * 80)
    assert worker_context().get_start_method() == "spawn"
