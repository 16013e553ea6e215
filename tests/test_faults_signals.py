"""Ctrl+C or SIGTERM at any moment of a real process is one line and a non-zero exit.

The moments the red team found: after the last output line, while the interpreter runs its
exit callbacks (F2: "Exception ignored in atexit callback ... KeyboardInterrupt" and exit
0); an ``experiment --workers 2`` whose workers are still importing torch (a traceback from
each; the fork server imports it for them now); and one whose workers are training (F11: their ``ddqna-job-*`` scratch folders were
left in the temp folder). Each test waits for a ready file or process in the child before
it signals.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from conftest import ROOT

ENV01 = ROOT / "saves" / "mazes" / "paper" / "env-01.yaml"
#: the child: main.py as a script, with one more exit callback that says "ready" and waits
AT_EXIT = """
import atexit, runpy, sys, time
ready = sys.argv[1]
def hold():
    open(ready, "w").close()
    time.sleep(120)
atexit.register(hold)
sys.argv = ["main.py", "plan", sys.argv[2]]
runpy.run_path("main.py", run_name="__main__")
"""
STUDY = """format: ddqna-experiment/1
name: faults
mazes: [{maze}]
algos: [ddqna, ddqn]
seeds: 1
episodes: 3000
test_episodes: 5
stack: 1
settings: {{max_steps: 200, hidden: 16, batch_size: 16, learning_starts: 16}}
"""


def as_from_a_terminal() -> None:
    """The child's SIGINT as a shell's foreground command has it: a test run from a background
    job (``make test &``) hands its children SIGINT ignored, and they rightly keep ignoring it."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def wait_for(condition, proc: subprocess.Popen, what: str) -> None:
    """Poll ``condition()`` until it holds; fail if the child ends first (a child that hangs is
    the test's timeout, pytest-timeout's)."""
    while not condition():
        assert proc.poll() is None, f"the child ended before {what}: {proc.communicate()}"
        time.sleep(0.01)


def lines(text: str) -> list[str]:
    return [line for line in text.splitlines() if line.strip()]


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_during_the_exit_callbacks_is_one_line_and_a_failure_exit(tmp_path, signum):
    ready = tmp_path / "ready"
    proc = subprocess.Popen(
        [sys.executable, "-c", AT_EXIT, str(ready), str(ENV01)],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=as_from_a_terminal,
    )
    wait_for(ready.exists, proc, "exit callback")
    proc.send_signal(signum)
    out, err = proc.communicate(timeout=60)
    assert "path:" in out  # the command had finished
    assert proc.returncode == 130, (proc.returncode, err)
    assert lines(err) == [f"interrupted ({signal.Signals(signum).name})"], err


def _workers(pid: int) -> list[int]:
    """The multiprocessing helpers among ``pid``'s children: spawned workers, or the fork
    server, which imports torch for the workers it forks."""
    try:
        children = Path(f"/proc/{pid}/task/{pid}/children").read_text().split()
    except OSError:
        return []
    found = []
    for child in children:
        try:
            command = Path(f"/proc/{child}/cmdline").read_bytes()
            if b"spawn_main" in command or b"forkserver" in command:
                found.append(int(child))
        except OSError:
            continue
    return found


def _loading_torch(pid: int) -> bool:
    """True once the process has mapped torch's library: it is inside ``import torch``."""
    try:
        return b"libtorch" in Path(f"/proc/{pid}/maps").read_bytes()
    except OSError:
        return False


def _study(tmp_path: Path, algos: str = "[ddqna, ddqn]") -> tuple[subprocess.Popen, Path]:
    config = tmp_path / "study.yaml"
    config.write_text(STUDY.format(maze=ENV01).replace("algos: [ddqna, ddqn]", f"algos: {algos}"))
    scratch = tmp_path / "tmp"
    scratch.mkdir()
    env = {**os.environ, "TMPDIR": str(scratch), "SDL_VIDEODRIVER": "dummy", "OMP_NUM_THREADS": "1"}
    proc = subprocess.Popen(
        [
            sys.executable,
            "main.py",
            "experiment",
            str(config),
            "--out",
            str(tmp_path / "out"),
            "--workers",
            "2",
        ]
        + ["--quiet"],
        cwd=ROOT,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,  # its own process group, as a terminal's Ctrl+C reaches it
        preexec_fn=as_from_a_terminal,
    )
    return proc, scratch


def _assert_one_interrupt_line(proc: subprocess.Popen) -> None:
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "Traceback" not in err and "KeyboardInterrupt" not in err, err
    shown = [line for line in lines(err) if not line.startswith("faults: ")]  # the start line
    assert len(shown) == 1 and shown[0].startswith("interrupted (SIGINT)"), err


@pytest.mark.slow
def test_ctrl_c_while_the_workers_import_torch_is_one_line(tmp_path):
    proc, _ = _study(tmp_path)
    wait_for(lambda: any(_loading_torch(pid) for pid in _workers(proc.pid)), proc, "a worker importing torch")
    os.killpg(proc.pid, signal.SIGINT)
    _assert_one_interrupt_line(proc)


@pytest.mark.slow
def test_ctrl_c_while_the_workers_train_leaves_no_scratch_folder(tmp_path):
    """The SB3 job's temporary scratch folder goes; the DQN job's folder in the study stays,
    with what it was made for, to be resumed (``tests/test_study_job_resume.py``)."""
    proc, scratch = _study(tmp_path, "[ddqna, ppo]")
    kept = tmp_path / "out" / "jobs"
    wait_for(
        lambda: any(scratch.glob("ddqna-job-*")) and any(kept.glob("job-*/job.json")), proc, "job folders"
    )
    os.killpg(proc.pid, signal.SIGINT)
    _assert_one_interrupt_line(proc)
    assert not list(scratch.glob("ddqna-job-*"))
    # a kept job says what it was made for; one stopped before it began (its folder holds only
    # the owner's lock) has nothing to resume, and the rerun starts it afresh
    for folder in kept.glob("job-*"):
        assert (folder / "job.json").is_file() or {p.name for p in folder.iterdir()} <= {".lock"}, folder


def test_a_libraries_own_keyboard_interrupt_in_a_study_says_what_was_kept(tmp_path, monkeypatch):
    """F12: after Ray started, Ctrl+C came back as a plain KeyboardInterrupt and the study said
    only "interrupted"."""
    from inprocess import run_main

    import agents.study.runner as runner

    def ray_like(*_args, **_kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(runner, "run_study", ray_like)
    config = ROOT / "assets" / "experiments" / "smoke.yaml"
    proc = run_main("experiment", str(config), "--out", str(tmp_path / "out"), "--quiet")
    assert proc.returncode == 130
    assert lines(proc.stderr) == [
        f"interrupted: finished runs are kept in {tmp_path / 'out' / 'runs'}; run the same command to continue"
    ]
