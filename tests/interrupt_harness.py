"""Interrupt ``main.main(['train', ...])`` with a real SIGINT at random moments, in one process.

Run by ``tests/test_interrupts.py`` as a subprocess: ``python tests/interrupt_harness.py
WORKDIR TRIALS SEED``. Importing torch and the project costs seconds, so this process imports
once and then runs the real command line ``TRIALS`` times: each trial starts ``train`` and a
timer thread sends SIGINT to this process (``os.kill``, through the kernel, as Ctrl+C does)
at a uniformly random moment in the first 70 % of the uninterrupted run's duration (where
training is); an interrupted trial is
then resumed with ``train --resume``. Prints one JSON object: per trial the delay, both exit
codes and both stderr texts. The caller compares every trial's files with the straight run.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import random
import signal
import sys
import threading
import time
import traceback
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import main as entry  # noqa: E402

ENV01 = str(ROOT / "saves" / "mazes" / "paper" / "env-01.yaml")
TRAIN_ARGS = [
    "--algo",
    "ddqna",
    "--episodes",
    "20",
    "--seed",
    "3",
    "--test-episodes",
    "0",
    "--quiet",
    "--checkpoint-every",
    "7",
    "--set",
    "hidden=16",
    "--set",
    "batch_size=16",
    "--set",
    "learning_starts=16",
]


def run(argv: list[str]) -> tuple[int | str, str]:
    """``main.main(argv)``: (exit code, or 'escaped: ...' when an exception got out; stderr)."""
    err = io.StringIO()
    try:
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            code = entry.main(argv)
    except BaseException:  # the very thing the test looks for: nothing may escape main()
        return "escaped", err.getvalue() + traceback.format_exc()
    return code, err.getvalue()


def main() -> int:
    """Run the trials and print the JSON report."""
    work, trials, seed = Path(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3])
    late: list[float] = []

    def record_late(*_) -> None:  # a signal that arrived after main() returned
        late.append(time.perf_counter())

    code, err = run(["train", ENV01, "--out", str(work / "warm-up"), *TRAIN_ARGS])  # the imports happen here
    assert code == 0, err
    started = time.perf_counter()
    code, err = run(["train", ENV01, "--out", str(work / "straight"), *TRAIN_ARGS])
    duration = time.perf_counter() - started
    assert code == 0, err
    rng = random.Random(seed)
    report = {"duration": duration, "trials": []}
    for i in range(trials):
        out = work / f"t{i:02d}"
        delay = rng.uniform(0.0, 0.7 * duration)  # training is the first part of the run
        lock = threading.Lock()
        running = [True]

        def fire() -> None:
            with lock:
                if running[0]:
                    os.kill(os.getpid(), signal.SIGINT)

        signal.signal(signal.SIGINT, signal.default_int_handler)  # what a fresh interpreter has
        timer = threading.Timer(delay, fire)
        timer.start()
        first = run(["train", ENV01, "--out", str(out), *TRAIN_ARGS])
        with lock:
            running[0] = False
            signal.signal(signal.SIGINT, record_late)
        timer.join()
        time.sleep(0.01)  # let a signal sent just before the end reach its handler
        if first[0] == 0:
            second = (None, "")
        elif (out / "run.yaml").exists():
            second = run(["train", "--resume", str(out), "--quiet", "--test-episodes", "0"])
        else:  # stopped before the run existed: there is nothing to resume, so start it again
            second = run(["train", ENV01, "--out", str(out), *TRAIN_ARGS])
        report["trials"].append(
            {
                "out": str(out),
                "delay": delay,
                "rc1": first[0],
                "err1": first[1],
                "rc2": second[0],
                "err2": second[1],
            }
        )
    report["late_signals"] = len(late)
    print(json.dumps(report))
    return 0


if __name__ == "__main__":
    sys.exit(main())
