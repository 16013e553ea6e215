"""Ctrl+C and SIGTERM, honoured only where the program's state is whole.

Two pieces:

- :func:`install_handlers` (the command line calls it first thing): SIGINT and SIGTERM raise
  :class:`Interrupted`, which the commands turn into one line on stderr and exit code 130.
  Every file is written atomically, so an exception anywhere outside training loses nothing.
- :func:`deferred` (the training loop runs inside it): there a signal only sets a flag. The
  loop checks :func:`requested` between two ``Trainer.step()`` calls, so a checkpoint never
  records an env or a replay one step ahead of the trainer's counters.

Only the main thread can install signal handlers; elsewhere both are no-ops and Python's
default behaviour stays. A handler set to ``SIG_IGN`` (the experiment's worker processes)
is left alone.
"""

from __future__ import annotations

import signal
import threading
from contextlib import contextmanager
from typing import Iterator

SIGNALS = (signal.SIGINT, signal.SIGTERM)
#: the exit code of an interrupted command (SIGTERM too: one code for "stopped, resumable")
EXIT_INTERRUPTED = 130


class Interrupted(KeyboardInterrupt):
    """Ctrl+C or SIGTERM; ``str(exc)`` is the one line to show."""

    def __init__(self, message: str = "interrupted"):
        super().__init__(message)
        self.message = message

    def __str__(self) -> str:
        return self.message


_pending: list[int] = []
#: signals that raised Interrupted, kept in case a library turned the exception into another
#: (an exception raised inside a callback from C++ comes back as a RuntimeError)
_raised: list[int] = []


def _raise(signum: int, _frame) -> None:
    _raised.append(signum)
    raise Interrupted(f"interrupted ({signal.Signals(signum).name})")


def raise_if_signalled() -> None:
    """Raise :class:`Interrupted` if a signal was raised since the last call and something
    caught it as an ordinary error; for loops that catch ``Exception`` to go on."""
    if _raised:
        signum = _raised[-1]
        _raised.clear()
        raise Interrupted(f"interrupted ({signal.Signals(signum).name})")


def forget_signals() -> None:
    """Start a fresh watch for :func:`raise_if_signalled`."""
    _raised.clear()


def _remember(signum: int, _frame) -> None:
    _pending.append(signum)


def _in_main_thread() -> bool:
    return threading.current_thread() is threading.main_thread()


def install_handlers() -> None:
    """Make SIGINT and SIGTERM raise :class:`Interrupted` (main thread only)."""
    if not _in_main_thread():
        return
    for signum in SIGNALS:
        if signal.getsignal(signum) is not signal.SIG_IGN:
            signal.signal(signum, _raise)


@contextmanager
def deferred() -> Iterator[None]:
    """Inside, SIGINT and SIGTERM only set a flag (see :func:`requested`); the previous
    handlers come back on exit, and a request nobody acted on is raised then, never lost."""
    if not _in_main_thread():
        yield
        return
    previous = {}
    for signum in SIGNALS:
        handler = signal.getsignal(signum)
        if handler is not signal.SIG_IGN:
            previous[signum] = handler
            signal.signal(signum, _remember)
    _pending.clear()
    try:
        yield
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
    if _pending:
        signum = _pending[-1]
        _pending.clear()
        raise Interrupted(f"interrupted ({signal.Signals(signum).name})")


def requested() -> bool:
    """True once SIGINT or SIGTERM arrived inside :func:`deferred`."""
    return bool(_pending)


def take() -> str:
    """Consume the request; returns the signal's name (``SIGINT``), for the message."""
    name = signal.Signals(_pending[-1]).name if _pending else "SIGINT"
    _pending.clear()
    return name


@contextmanager
def sigint_blocked() -> Iterator[None]:
    """Inside, SIGINT is blocked (held back, not lost) in this thread, and every process
    started here begins with it blocked: a worker that is still importing torch cannot be
    interrupted into a traceback before it sets its own disposition (see
    ``agents.study.backends.ignore_sigint``). A Ctrl+C that came meanwhile is raised on exit.

    Multiprocessing's resource tracker unblocks SIGINT when it starts, so it is started first.
    """
    if not hasattr(signal, "pthread_sigmask") or not _in_main_thread():
        yield
        return
    from multiprocessing import resource_tracker

    resource_tracker.ensure_running()
    old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)
