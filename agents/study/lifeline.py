"""A study's helper processes live only as long as the driver that started them.

A worker or the progress manager whose driver was killed (a closed terminal, an out-of-memory
kill, SIGKILL) went on training and writing into the study's ``jobs/`` folder, racing the
study run the user started next. Every such process calls :func:`worker_init` first:

- a watchdog thread asks every :data:`WATCH_SECONDS` whether the driver has ended (Linux: a
  pidfd of the driver; elsewhere: the helper's parent PID changed) and ends the process then.
  The helper's parent is the driver's fork server (``agents.study.backends``), which its
  children keep alive, so the driver itself is what is watched;
- on Linux the kernel also sends it SIGKILL when its parent dies (``prctl(PR_SET_PDEATHSIG)``:
  a spawned helper's parent is the driver);
- :func:`driver_gone` is asked before a job writes (its episode callback, its kept folder),
  so even a process the watchdog has not caught yet stops before it writes anything.

SIGKILL, not SIGTERM: a terminated training saves a checkpoint on its way out, which is
exactly a write after the driver is gone. The files stay whole all the same: every one is
written to a temporary name and renamed, and a killed writer's temporary file is removed by
the next process that locks the folder.
"""

from __future__ import annotations

import os
import select
import signal
import sys
import threading

#: seconds between two looks of the watchdog at the driver (``driver_gone``)
WATCH_SECONDS = 0.25
#: ``prctl`` option: the signal the kernel sends this process when its parent dies
PR_SET_PDEATHSIG = 1

#: the PID of this helper's parent when it started: the driver, or the driver's fork server
#: (None: this process is the driver)
_parent: int | None = None
#: a pidfd of the driver (Linux), readable once the driver has exited; None where there is none
_driver_fd: int | None = None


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


def parent_of(pid: int) -> int | None:
    """The parent PID of process ``pid`` (Linux's ``/proc``), None where it cannot be read."""
    try:
        with open(f"/proc/{int(pid)}/stat", encoding="ascii", errors="replace") as handle:
            # "pid (name) state ppid ...": the name may hold spaces and parentheses
            return int(handle.read().rsplit(")", 1)[1].split()[1])
    except (OSError, IndexError, ValueError):
        return None


def works_for(driver: int, parent: int) -> bool:
    """True when a helper whose parent is ``parent`` was started for ``driver``: by the driver
    itself (spawned) or by the fork server the driver started."""
    return parent == driver or parent_of(parent) in (driver, None)


def driver_gone() -> bool:
    """True when the driver this helper works for has ended. Where the kernel gives a handle on
    the driver itself (Linux's pidfd) that is what is asked: a fork server's children keep it
    alive, so its PID, the helper's parent, says nothing. Elsewhere: the helper's parent is no
    longer the one it started with."""
    if _parent is None:
        return False
    if _driver_fd is not None:
        return bool(select.select([_driver_fd], [], [], 0)[0])  # readable once the driver exits
    return os.getppid() != _parent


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
    and stops its helpers itself), and tied to the life of ``driver`` (the driver's PID; the
    helper's parent is the driver or the driver's fork server)."""
    global _parent, _driver_fd

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if hasattr(signal, "pthread_sigmask"):  # started with SIGINT blocked (interrupts.sigint_blocked)
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
    if driver is None:
        return
    set_parent_death_signal()
    _parent = os.getppid()
    try:
        _driver_fd = os.pidfd_open(int(driver))
    except ProcessLookupError:  # the driver is gone already
        os.kill(os.getpid(), signal.SIGKILL)
    except (AttributeError, OSError):  # no pidfd here (macOS, an old kernel): the parent's PID
        _driver_fd = None
    if not works_for(int(driver), _parent):  # the driver died before prctl: no kernel signal then
        os.kill(os.getpid(), signal.SIGKILL)
    stop_if_orphaned()
    threading.Thread(target=_watch, name="driver-watchdog", daemon=True).start()
