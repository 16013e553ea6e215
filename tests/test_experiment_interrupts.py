"""Ctrl+C in ``experiment``: with 1 or 2 workers, one line, exit 130, the finished runs kept,
no traceback from the driver or a worker, nothing swallowed; the same command then finishes
the study with the results of an uninterrupted one."""

from __future__ import annotations

import csv
import os
import signal
import subprocess
import time
from pathlib import Path

import pytest
from inprocess import run_main, start_gated, wait_ready

from conftest import ROOT

STUDY = """format: ddqna-experiment/1
name: ctrlc
mazes: [{maze}]
algos: [ddqna, ddqn]
seeds: 2
episodes: 15
test_episodes: 5
stack: 1
settings: {{max_steps: 50}}
"""
#: results.csv columns that are wall-clock times
TIME_COLUMNS = ("second",)


def write_study(folder: Path) -> Path:
    """A 4-job study (2 DDQNA, 2 DDQN runs, one per job) on env-01 that takes some seconds."""
    path = folder / "ctrlc.yaml"
    path.write_text(STUDY.format(maze=ROOT / "saves" / "mazes" / "paper" / "env-01.yaml"))
    return path


def experiment(config: Path, out: Path, workers: int) -> subprocess.CompletedProcess:
    """``main.py experiment`` in this process (``tests/inprocess.py``)."""
    return run_main("experiment", str(config), "--out", str(out), "--workers", str(workers), "--quiet")


def interrupted_experiment(config: Path, out: Path, workers: int) -> subprocess.Popen:
    """``main.py experiment`` in a real process in its own process group, as a terminal runs
    it, that waits after writing its first run folder (``tests/gated_main.py``)."""
    return start_gated(
        "run-files",
        "experiment",
        str(config),
        "--out",
        str(out),
        "--workers",
        str(workers),
        "--quiet",
        new_session=True,
    )


def results(out: Path) -> list[dict[str, str]]:
    """results.csv rows without the timing columns."""
    with open(out / "results.csv", newline="") as handle:
        return [
            {k: v for k, v in row.items() if not any(t in k for t in TIME_COLUMNS)}
            for row in csv.DictReader(handle)
        ]


def finished_runs(out: Path) -> set[str]:
    """Run folders with a test.json (written last)."""
    return {p.parent.name for p in (out / "runs").glob("*/test.json")}


@pytest.fixture(scope="module")
def straight(tmp_path_factory) -> tuple[Path, Path]:
    """The study run without interruption: (config, out)."""
    folder = tmp_path_factory.mktemp("ctrlc")
    config = write_study(folder)
    # packing, hence every number, is the same with any --workers
    result = experiment(config, folder / "straight", 1)
    assert result.returncode == 0, result.stderr
    return config, folder / "straight"


@pytest.mark.slow
@pytest.mark.xdist_group("ctrlc")  # one worker computes ``straight`` once for both
@pytest.mark.parametrize("workers", [1, 2])
def test_ctrl_c_in_a_study_is_one_line_and_the_rerun_matches(straight, tmp_path, workers):
    config, reference = straight
    out = tmp_path / "study"
    proc = interrupted_experiment(config, out, workers)
    try:
        wait_ready(proc)  # one run folder is written; the driver waits there
        before = finished_runs(out)
        os.killpg(proc.pid, signal.SIGINT)  # the terminal's Ctrl+C: the driver and every worker
        _, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.communicate()
    assert proc.returncode == 130, err
    assert "Traceback" not in err and "Error" not in err, err
    lines = [
        line for line in err.splitlines() if line.strip() and not line.startswith("ctrlc: ")
    ]  # the start line
    assert (
        len(lines) == 1 and lines[0].startswith("interrupted (SIGINT)") and "run the same command" in lines[0]
    ), err
    kept = finished_runs(out)
    assert len(before) == 1 and before <= kept and len(kept) < 4
    rerun = experiment(config, out, 1)  # spawning workers costs seconds; the numbers do not depend on them
    assert rerun.returncode == 0, rerun.stderr
    assert f"{len(kept)} already finished" in rerun.stderr
    # a job stopped mid-training continued from its kept checkpoint: the same numbers, and
    # results.csv says which runs were resumed
    again, straight_rows = results(out), results(reference)
    assert [r.pop("train_resumed") for r in straight_rows] == ["False"] * len(straight_rows)
    resumed = [r.pop("train_resumed") for r in again]
    assert again == straight_rows
    assert all(flag == "False" for flag, row in zip(resumed, again) if row["run"] in kept)


def test_a_ctrl_c_that_a_library_turned_into_an_error_still_stops_a_one_worker_study(monkeypatch):
    """The swallowed Ctrl+C: a KeyboardInterrupt raised inside a callback from C++ comes back
    as a RuntimeError, which the one-worker loop took for a failed job and went on."""
    import agents.study.backends as backends
    from agents.runs import interrupts

    calls = []

    def job(payload, _queue=None):
        calls.append(payload["job"])
        try:
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.2)
        except KeyboardInterrupt as exc:
            raise RuntimeError("wrapped by a C++ callback") from exc
        return {"job": payload["job"]}

    monkeypatch.setattr(backends, "execute_job", job)
    previous = {signum: signal.getsignal(signum) for signum in interrupts.SIGNALS}
    interrupts.install_handlers()
    try:
        with pytest.raises(interrupts.Interrupted, match="SIGINT"):
            backends.run_local(
                [{"job": 0}, {"job": 1}], 1, on_result=lambda r: None, on_error=lambda i, t: None
            )
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
    assert calls == [0]
