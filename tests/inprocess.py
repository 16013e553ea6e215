"""``main.main(argv)`` in this process, captured like a subprocess run.

Importing torch and the project costs a subprocess seconds on a busy 2-core machine; tests
that only need the command's exit code, output and files call the real entry point here.
"""

from __future__ import annotations

import contextlib
import io
import subprocess

import main as entry


def run_main(*args: str) -> subprocess.CompletedProcess:
    """Run ``python main.py ARGS`` in-process; exceptions that escape ``main`` propagate."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = entry.main(list(args))
    return subprocess.CompletedProcess(["main.py", *args], code, out.getvalue(), err.getvalue())
