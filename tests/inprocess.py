"""``main.main(argv)`` in this process, captured like a subprocess run.

Importing torch and the project costs a subprocess seconds on a busy 2-core machine; tests
that only need the command's exit code, output and files call the real entry point here.
The tests where a real process is the point (signals, SIGKILL, a kill mid-write, the exit
code of ``main.py`` itself) start one with ``main_process``.
"""

from __future__ import annotations

import contextlib
import io
import os
import subprocess
import sys
from pathlib import Path

import main as entry

ROOT = Path(__file__).resolve().parent.parent
#: headless SDL for the commands that draw (screenshot, the demo job)
HEADLESS = {"SDL_VIDEODRIVER": "dummy", "SDL_AUDIODRIVER": "dummy"}


def run_main(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    """Run ``python main.py ARGS`` in-process; exceptions that escape ``main`` propagate.

    A usage error's ``SystemExit`` (argparse exits 2) becomes the exit code, as in a process.
    """
    for name, value in HEADLESS.items():
        os.environ.setdefault(name, value)
    out, err = io.StringIO(), io.StringIO()
    with contextlib.ExitStack() as stack:
        if cwd is not None:
            stack.enter_context(contextlib.chdir(cwd))
        stack.enter_context(contextlib.redirect_stdout(out))
        stack.enter_context(contextlib.redirect_stderr(err))
        try:
            code = entry.main(list(args))
        except SystemExit as exc:
            code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
            if exc.code is not None and not isinstance(exc.code, int):
                print(exc.code, file=sys.stderr)
    return subprocess.CompletedProcess(["main.py", *args], code, out.getvalue(), err.getvalue())


def main_process(*args: str, cwd: Path = ROOT, timeout: float = 300) -> subprocess.CompletedProcess:
    """Run ``python main.py ARGS`` as a real process and capture its output."""
    env = {**os.environ, **HEADLESS}
    return subprocess.run(
        [sys.executable, str(ROOT / "main.py"), *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=timeout,
        env=env,
    )


def start_gated(point: str, *args: str, new_session: bool = False) -> subprocess.Popen:
    """Start ``main.py ARGS`` in a real process that pauses at ``point`` (``tests/gated_main.py``).

    stdout and stderr are pipes (text); call ``wait_ready`` before signalling the process.
    ``new_session`` puts it in its own process group, as a terminal does (for ``os.killpg``).
    """
    return subprocess.Popen(
        [sys.executable, str(ROOT / "tests" / "gated_main.py"), point, *args],
        cwd=ROOT,
        env={**os.environ, **HEADLESS},
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=new_session,
    )


def wait_ready(proc: subprocess.Popen) -> None:
    """Read the process's stdout up to its ``READY`` line; fail if it ended without one."""
    for line in proc.stdout:
        if line.startswith("READY "):
            return
    proc.wait()
    raise AssertionError(
        f"the process ended (exit {proc.returncode}) before its ready point: {proc.stderr.read()}"
    )
