"""Ctrl+C in ``experiment``: with 1 or 2 workers, one line, exit 130, the finished runs kept,
no traceback from the driver or a worker, nothing swallowed; the same command then finishes
the study with the results of an uninterrupted one."""

from __future__ import annotations

import csv
import os
import signal
import subprocess
import sys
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
# one worker here; two workers, and the moments around the pool's start, are
# test_ctrl_c_at_any_moment_of_a_two_worker_study's
@pytest.mark.parametrize("workers", [1])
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


# --- the interrupt path as one design: any moment, 2 workers, a sequential study -----------

SEQUENTIAL = """format: ddqna-experiment/1
name: anytime
mazes: [{first}, {second}]
algos: [ddqna]
seeds: 2
stack: 1
protocol: sequential
episodes: {episodes}
test_episodes: 2
settings: {{max_steps: 30, hidden: 16, batch_size: 16, learning_starts: 16}}
"""
#: where a Ctrl+C is sent (``tests/gated_main.py``): before the pool, while its manager and its
#: first worker start, between two stages of a chain, while the report is written
MOMENTS = ("study-start", "manager", "worker", "run-files", "report")
#: the moments whose rerun is run and compared: the half-started manager (which hung), a stop
#: between stages (a chain resumes mid-way) and during the report (every run kept). Before the
#: pool or while a worker starts nothing is trained yet: that rerun is the study from scratch,
#: which the other tests here run already.
RERUN_MOMENTS = ("manager", "run-files", "report")


def write_sequential(folder: Path, episodes: int = 12) -> Path:
    """A sequential study of two stages, two seeds, one run per job: 4 jobs in 2 chains."""
    mazes = ROOT / "saves" / "mazes" / "paper"
    path = folder / f"anytime-{episodes}.yaml"
    path.write_text(
        SEQUENTIAL.format(first=mazes / "env-01.yaml", second=mazes / "env-02.yaml", episodes=episodes)
    )
    return path


def group_alive(pgid: int) -> list[str]:
    """The processes still in the process group (``pgrep -g``)."""
    found = subprocess.run(["pgrep", "-a", "-g", str(pgid)], capture_output=True, text=True)
    return found.stdout.strip().splitlines()


def wait_group_gone(pgid: int, seconds: float) -> list[str]:
    """Wait up to ``seconds`` for the process group to be empty; what is left then."""
    deadline = time.monotonic() + seconds
    while (left := group_alive(pgid)) and time.monotonic() < deadline:
        time.sleep(0.05)
    return left


def kill_group(proc: subprocess.Popen) -> None:
    """The test's own clean-up: SIGKILL to the group it started."""
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    proc.communicate()


def study_lines(err: str) -> list[str]:
    """stderr without the progress bar and the study's opening line."""
    return [
        line
        for line in err.replace("\r", "\n").splitlines()
        if line.strip() and not line.startswith("anytime:") and "runs [" not in line
    ]


@pytest.fixture(scope="module")
def sequential(tmp_path_factory) -> tuple[Path, Path]:
    """(config, the study run straight through)."""
    folder = tmp_path_factory.mktemp("anytime")
    config = write_sequential(folder)
    result = experiment(config, folder / "straight", 1)
    assert result.returncode == 0, result.stderr
    return config, folder / "straight"


@pytest.mark.slow
@pytest.mark.xdist_group("anytime")
@pytest.mark.parametrize("moment", MOMENTS)
def test_ctrl_c_at_any_moment_of_a_two_worker_study(sequential, tmp_path, moment):
    """One line, exit 130, every process of the group gone, and the same command finishes
    the study with the numbers of one never stopped. A Ctrl+C while the progress manager
    started left it half made: an AttributeError from its shutdown(), and the driver waited
    for ever on the manager's server at exit."""
    config, reference = sequential
    out = tmp_path / "study"
    # no --quiet: the progress bar is what the manager serves
    proc = start_gated(
        moment, "experiment", str(config), "--out", str(out), "--workers", "2", new_session=True
    )
    try:
        wait_ready(proc)
        os.killpg(proc.pid, signal.SIGINT)
        _, err = proc.communicate(timeout=60)
        left = wait_group_gone(proc.pid, 10.0)
    finally:
        if proc.poll() is None:
            kill_group(proc)
    assert proc.returncode == 130, err
    assert "Traceback" not in err and "Error" not in err, err
    lines = study_lines(err)
    assert len(lines) == 1 and lines[0].startswith("interrupted (SIGINT)"), err
    assert left == [], left
    if moment in RERUN_MOMENTS:
        rerun = experiment(config, out, 1)
        assert rerun.returncode == 0, rerun.stderr
        assert _numbers(out) == _numbers(reference)


def _numbers(out: Path) -> list[dict[str, str]]:
    """results.csv without times and the resumed flag (a job stopped mid-way resumes)."""
    return [{k: v for k, v in row.items() if k != "train_resumed"} for row in results(out)]


def _wait_for(predicate, seconds: float, proc: subprocess.Popen) -> None:
    deadline = time.monotonic() + seconds
    while not predicate():
        assert proc.poll() is None, proc.communicate()[1]
        assert time.monotonic() < deadline, "timed out"
        time.sleep(0.02)


def _owner(out: Path, job: int) -> int | None:
    """The PID in a kept job folder's lock: the process that owns the job now."""
    try:
        text = (out / "jobs" / f"job-{job}" / ".lock").read_text().strip()
    except OSError:
        return None
    return int(text) if text.isdigit() else None


def _workers(driver: int) -> list[int]:
    """The pool's worker processes of a study run with --quiet (no progress manager): the
    children of the driver's fork server."""

    def children(pid: int, pattern: str) -> list[int]:
        found = subprocess.run(["pgrep", "-P", str(pid), "-f", pattern], capture_output=True, text=True)
        return [int(child) for child in found.stdout.split()]

    return [worker for server in children(driver, "forkserver") for worker in children(server, "forkserver")]


def _files(out: Path) -> dict[str, tuple[int, int]]:
    return {
        str(p.relative_to(out)): (p.stat().st_mtime_ns, p.stat().st_size)
        for p in out.rglob("*")
        if p.is_file()
    }


def _start_two_worker_study(config: Path, out: Path, *extra: str) -> subprocess.Popen:
    """``main.py experiment CONFIG --out OUT --workers 2`` as a real process in its own session."""
    return subprocess.Popen(
        [
            sys.executable,
            str(ROOT / "main.py"),
            "experiment",
            str(config),
            "--out",
            str(out),
            "--workers",
            "2",
            *extra,
        ],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )


@pytest.mark.slow
def test_workers_die_with_a_killed_driver_and_write_nothing_more(tmp_path):
    """SIGKILL to the driver alone (a closed terminal, an out-of-memory kill): its workers
    went on for minutes writing into jobs/, racing the next run of the study."""
    config = write_sequential(tmp_path, episodes=400)
    out = tmp_path / "study"
    proc = _start_two_worker_study(config, out)
    try:
        started = [out / "jobs" / f"job-{job}" / "job.json" for job in (0, 2)]
        _wait_for(lambda: all(p.is_file() for p in started), 120, proc)  # both chains' first stages train
        os.kill(proc.pid, signal.SIGKILL)
        proc.communicate(timeout=10)
        killed = _files(out)
        left = wait_group_gone(proc.pid, 3.0)
        time.sleep(1.0)
    finally:
        kill_group(proc)
    assert left == [], left
    assert _files(out) == killed


@pytest.mark.slow
def test_a_killed_worker_stops_the_study_in_one_line(tmp_path):
    """SIGKILL to one worker: BrokenProcessPool's traceback for every job the pool had, or
    "1 jobs failed (see above)". Now: one line naming the worker, exit 130 (stopped, go on
    with the same command), no process left, and the same command finishes the study."""
    config = write_sequential(tmp_path)  # killed as job 1 starts: it has every episode to go
    out = tmp_path / "study"
    proc = _start_two_worker_study(config, out, "--quiet")
    try:
        _wait_for(
            lambda: (out / "jobs" / "job-1" / "job.json").is_file(), 120, proc
        )  # chain 0's second stage
        victim = _owner(out, 1) or _workers(proc.pid)[0]
        os.kill(victim, signal.SIGKILL)
        _, err = proc.communicate(timeout=60)
        left = wait_group_gone(proc.pid, 10.0)
    finally:
        kill_group(proc)
    assert proc.returncode == 130, err
    assert "Traceback" not in err, err
    lines = study_lines(err)
    assert len(lines) == 1 and lines[0].startswith(
        f"a worker process died (pid {victim}, killed by SIGKILL)"
    ), err
    assert "run the same command to continue" in lines[0]
    assert left == [], left
    rerun = experiment(config, out, 1)
    assert rerun.returncode == 0, rerun.stderr


def test_a_job_folder_owned_by_another_process_is_not_written(tmp_path, monkeypatch):
    """A job's files are written only by the process holding its folder's lock: a worker of
    a dead driver still ending holds it, and the next owner waits, then refuses in one line."""
    import agents.study.kept as kept
    from agents.errors import AgentError
    from agents.runs.lock import FolderLock
    from agents.study.config import load_study
    from agents.study.packing import pack
    from agents.study.plan import expand
    from agents.study.worker import execute_job, job_payload

    study = load_study(write_sequential(tmp_path))
    out = tmp_path / "study"
    job = pack(expand(study, out), study.stack)[0]
    payload = {**job_payload(job), "keep_dir": str(out / "jobs" / "job-0")}
    monkeypatch.setattr(kept, "LOCK_WAIT_SECONDS", 0.3)
    with FolderLock(out / "jobs" / "job-0"):
        (out / "jobs" / "job-0" / "job.json").write_text("the owner's")
        with pytest.raises(AgentError, match=f"in use by process {os.getpid()}"):
            execute_job(payload)
        assert (out / "jobs" / "job-0" / "job.json").read_text() == "the owner's"


LIFELINE_CHILD = """
import os, sys, time
sys.path.insert(0, {root!r})
import agents.study.lifeline as lifeline
if {watchdog_only}:
    lifeline.set_parent_death_signal = lambda *args: False  # macOS: the watchdog alone
lifeline.worker_init(os.getppid())
print(os.getpid(), flush=True)
time.sleep(60)
"""


@pytest.mark.parametrize("watchdog_only", [False, True])
def test_a_helper_process_dies_with_its_driver(tmp_path, watchdog_only):
    """``worker_init``: the kernel's parent-death signal (Linux), else the watchdog."""
    child = LIFELINE_CHILD.format(root=str(ROOT), watchdog_only=watchdog_only)
    _assert_helper_dies_with(
        f"import subprocess, sys, time; subprocess.Popen([sys.executable, '-c', {child!r}]); time.sleep(60)"
    )


def test_a_helper_forked_by_a_server_that_outlives_the_driver_dies_with_the_driver(tmp_path):
    """A fork server's children keep it alive (they hold its pipe from the driver), so a
    worker whose parent is the server must watch the driver itself, not its parent."""
    helper = LIFELINE_CHILD.format(root=str(ROOT), watchdog_only=True).replace(
        "lifeline.worker_init(os.getppid())", "lifeline.worker_init(int(sys.argv[1]))"
    )
    server = (  # stands for the fork server: starts the helper for the driver, then stays
        "import subprocess, sys, time; "
        f"subprocess.Popen([sys.executable, '-c', {helper!r}, sys.argv[1]]); time.sleep(60)"
    )
    _assert_helper_dies_with(
        "import os, subprocess, sys, time; "
        f"subprocess.Popen([sys.executable, '-c', {server!r}, str(os.getpid())]); time.sleep(60)"
    )


def _assert_helper_dies_with(driver_code: str) -> None:
    """Run ``driver_code`` as a driver whose helper prints its PID, SIGKILL the driver, and
    assert the helper is gone within 3 s."""
    driver = subprocess.Popen(
        [sys.executable, "-c", driver_code], stdout=subprocess.PIPE, text=True, start_new_session=True
    )
    try:
        pid = int(driver.stdout.readline())
        os.kill(driver.pid, signal.SIGKILL)
        driver.wait(timeout=10)
        deadline = time.monotonic() + 3.0
        while time.monotonic() < deadline and _alive(pid):
            time.sleep(0.02)
        assert not _alive(pid)
    finally:
        kill_group(driver)


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().split(")")[-1].split()[0]
    except OSError:
        return False
    return state != "Z"  # a zombie has ended; only its parent (gone) would reap it
