"""A study's helper processes live only as long as the driver that started them.

A worker or the progress manager whose driver was killed (a closed terminal, an out-of-memory
kill, SIGKILL) went on training and writing into the study's ``jobs/`` folder, racing the
study run the user started next. Every such process calls :func:`worker_init` first:

- on Linux the kernel sends it SIGKILL when its parent dies (``prctl(PR_SET_PDEATHSIG)``);
- everywhere a watchdog thread checks the parent's PID every :data:`WATCH_SECONDS` and ends
  the process when the driver is gone (macOS, or a parent that died before ``prctl``);
- :func:`driver_gone` is asked before a job writes (its episode callback, its kept folder),
  so even a process the watchdog has not caught yet stops before it writes anything.

SIGKILL, not SIGTERM: a terminated training saves a checkpoint on its way out, which is
exactly a write after the driver is gone. The files stay whole all the same: every one is
written to a temporary name and renamed, and a killed writer's temporary file is removed by
the next process that locks the folder.
"""

from __future__ import annotations

import os
import signal
import sys
import threading

#: seconds between two looks of the watchdog at the parent's PID
WATCH_SECONDS = 0.25
#: ``prctl`` option: the signal the kernel sends this process when its parent dies
PR_SET_PDEATHSIG = 1

#: the PID of the driver this process works for (None: this process is the driver)
_driver: int | None = None


def set_parent_death_signal(signum: int = signal.SIGKILL) -> bool:
    """Ask the kernel (Linux) to send ``signum`` when the parent dies; False where it cannot."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        return libc.prctl(PR_SET_PDEATHSIG, int(signum), 0, 0, 0) == 0
    except (OSError, AttributeError):
        return False


def driver_gone() -> bool:
    """True when this process works for a driver that is no longer its parent (dead)."""
    return _driver is not None and os.getppid() != _driver


def stop_if_orphaned() -> None:
    """End this process at once (SIGKILL, no clean-up, no write) when its driver is gone."""
    if driver_gone():
        os.kill(os.getpid(), signal.SIGKILL)


def _watch() -> None:
    stopped = threading.Event()
    while not stopped.wait(WATCH_SECONDS):
        stop_if_orphaned()


def worker_init(driver: int | None = None) -> None:
    """First thing in a worker or manager process: Ctrl+C ignored (the driver alone decides,
    and stops its helpers itself), and tied to the life of ``driver`` (its parent's PID)."""
    global _driver

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if hasattr(signal, "pthread_sigmask"):  # started with SIGINT blocked (interrupts.sigint_blocked)
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
    if driver is None:
        return
    _driver = int(driver)
    set_parent_death_signal()
    stop_if_orphaned()  # the driver may have died before prctl: the kernel would not tell us then
    threading.Thread(target=_watch, name="driver-watchdog", daemon=True).start()
