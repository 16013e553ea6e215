"""``python main.py ARGS`` with a pause at a named point, for the tests that signal a real process.

``python tests/gated_main.py POINT ARGS...`` runs ``main.main(ARGS)`` in a fresh process and
exits with its code, as ``main.py`` does. The first time the program reaches ``POINT`` it
prints ``READY POINT`` on stdout and waits there for the test's signal, so the signal always
finds the program at that point and never after it has finished:

- ``checkpoint``: the training loop, at the first ``Trainer.step()`` after the first
  checkpoint was written (a step boundary; the loop's own signal handling then runs).
- ``run-files``: the study driver, right after it wrote the first finished run folder.
- ``study-start``: the study driver, before it starts any process.
- ``manager``: the study driver, once the progress manager's process started, before it answered.
- ``worker``: the study driver, once the first pool worker process started.
- ``report``: the study driver, once every job has ended, as it writes the report.

A SIGINT or SIGTERM ends the wait: the program's own handler either sets the training loop's
flag (``interrupts.deferred``) or raises ``Interrupted`` out of the wait. A SIGKILL ends it
too. A wait that nothing ends gives up after ``WAIT_SECONDS`` and lets the program go on (the
test then sees a run that was not interrupted and fails).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

#: how long the program waits at the point for a signal before it carries on
WAIT_SECONDS = 300.0


def wait_for_signal(point: str) -> None:
    """Say the program is at ``point``, then wait until a signal was taken."""
    from agents.runs import interrupts

    print(f"READY {point}", flush=True)
    deadline = time.monotonic() + WAIT_SECONDS
    while not interrupts.requested() and time.monotonic() < deadline:
        time.sleep(0.005)


def gate_checkpoint() -> None:
    """Pause at the first training step after the first checkpoint was saved."""
    import agents.learning.checkpoint as checkpoint
    from agents.learning.trainer import Trainer

    state = {"saved": False, "paused": False}
    real_save, real_step = checkpoint.save_checkpoint, Trainer.step

    def save_checkpoint(*args, **kwargs):
        result = real_save(*args, **kwargs)
        state["saved"] = True
        return result

    def step(self, *args, **kwargs):
        if state["saved"] and not state["paused"]:
            state["paused"] = True
            wait_for_signal("checkpoint")
        return real_step(self, *args, **kwargs)

    checkpoint.save_checkpoint = save_checkpoint
    Trainer.step = step


def gate_run_files() -> None:
    """Pause right after the study driver wrote its first run folder."""
    import agents.study.runner as runner

    state = {"paused": False}
    real_write = runner.write_run_files

    def write_run_files(*args, **kwargs):
        result = real_write(*args, **kwargs)
        if not state["paused"]:
            state["paused"] = True
            wait_for_signal("run-files")
        return result

    runner.write_run_files = write_run_files


def gate_process(point: str, target: str) -> None:
    """Pause right after the driver started its first process running ``target`` (the
    progress manager's ``_run_server``: before the server answered, where an interrupt once
    left a half-started manager; a pool worker's ``_process_worker``)."""
    from multiprocessing.process import BaseProcess

    state = {"paused": False}
    real_start = BaseProcess.start

    def start(self):
        name = getattr(getattr(self, "_target", None), "__name__", "")  # start() deletes it
        real_start(self)
        if not state["paused"] and name == target:
            state["paused"] = True
            wait_for_signal(point)

    BaseProcess.start = start


def gate_study_start() -> None:
    """Pause in the study driver just before it starts its backend (no process started yet)."""
    import agents.study.runner as runner

    real = runner.run_local

    def run_local(*args, **kwargs):
        wait_for_signal("study-start")
        return real(*args, **kwargs)

    runner.run_local = run_local


def gate_report() -> None:
    """Pause once every job has ended, as the report is being written."""
    import agents.study.results as results

    real = results.write_results_csv

    def write_results_csv(*args, **kwargs):
        wait_for_signal("report")
        return real(*args, **kwargs)

    results.write_results_csv = write_results_csv


GATES = {
    "checkpoint": gate_checkpoint,
    "run-files": gate_run_files,
    "study-start": gate_study_start,
    "manager": lambda: gate_process("manager", "_run_server"),
    "worker": lambda: gate_process("worker", "_process_worker"),
    "report": gate_report,
}


def main() -> int:
    """Install the gate named by ``sys.argv[1]``, then run the command line after it."""
    point, argv = sys.argv[1], sys.argv[2:]
    from agents.runs import interrupts

    interrupts.install_handlers()  # as main() does first: a signal in the imports below is one line
    GATES[point]()
    import main as entry

    return entry.main(argv)


if __name__ == "__main__":
    sys.exit(main())
