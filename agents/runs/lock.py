"""One writer per output folder: an exclusive OS lock on ``DIR/.lock`` while a command writes DIR.

``train``, ``test`` and ``experiment`` take the lock on the folder they write before they
look at what is in it, so two processes started together on one ``--out`` cannot both
decide the folder is free: the second is refused with one line naming the holder's PID.
The lock is ``fcntl.flock`` (Linux and macOS): the kernel drops it when the holder exits,
even after SIGKILL, so a stale ``.lock`` file never blocks anyone. The file stays in the
folder; only the lock on it matters.

A locked folder is the folder a command was given: while it is held, every write below it
follows no link (``infra.confine``), and ``.lock`` itself is opened without following one (a
``.lock`` link in a folder someone handed over overwrote its target with a PID). A shipped
folder is refused before anything is made.
"""

from __future__ import annotations

import errno
import fcntl
import os
import time
from pathlib import Path

from agents.errors import AgentError
from infra.confine import LinkError, WriteRefused, add_root, check_path, remove_root
from infra.fileio import regular_file_problem, remove_stale_temps

LOCK_NAME = ".lock"


class FolderLock:
    """``with FolderLock(dir):`` holds the folder's lock (non-blocking: refused when taken)."""

    def __init__(self, folder: str | os.PathLike, clean_temps: bool = True, depth: int = 2):
        """``clean_temps``: once locked, delete the temporary files killed writers left in the
        folder and ``depth`` levels of subfolders."""
        self.folder = Path(folder)
        self.clean_temps = clean_temps
        self.depth = depth
        self._fd: int | None = None
        self.removed: list[Path] = []

    def acquire(self) -> "FolderLock":
        """Take the lock or raise ``AgentError`` naming the process that holds it; a ``.lock``
        that is a link (or no file) raises ``LinkError`` / ``OSError`` naming it."""
        path = self.folder / LOCK_NAME
        # before the folder is made (a refused command leaves nothing): a shipped folder, or
        # a link below the folder of the command holding this one (a study's DIR/jobs)
        check_path(path)
        flags = os.O_RDWR | os.O_CREAT | os.O_CLOEXEC | os.O_NOFOLLOW | os.O_NONBLOCK
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
            fd = os.open(path, flags, 0o644)
        except OSError as exc:
            if exc.errno == errno.ELOOP and os.path.islink(path):
                raise LinkError(path) from None
            raise OSError(exc.errno, exc.strerror, str(path)) from None
        problem = regular_file_problem(os.fstat(fd).st_mode)
        if problem is not None:  # a pipe or a device: never truncate or write it
            os.close(fd)
            raise WriteRefused(errno.EINVAL, f"is {problem}, not a lock file; remove it", str(path))
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = _holder(fd)
            os.close(fd)
            raise busy_error(self.folder, holder) from None
        except OSError as exc:
            os.close(fd)
            raise OSError(exc.errno, exc.strerror, str(path)) from None
        self._fd = fd
        add_root(self.folder)
        try:  # the PID is only for the message of a process that is refused
            os.ftruncate(fd, 0)
            os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        except OSError:
            pass  # a full disk: the lock holds all the same; the next command will say why it fails
        if self.clean_temps:
            self.removed = remove_stale_temps(self.folder, self.depth)
        return self

    def release(self) -> None:
        """Drop the lock (the kernel does it anyway when the process ends)."""
        if self._fd is not None:
            remove_root(self.folder)
            try:
                fcntl.flock(self._fd, fcntl.LOCK_UN)
            finally:
                os.close(self._fd)
                self._fd = None

    def __enter__(self) -> "FolderLock":
        return self.acquire()

    def __exit__(self, *_exc) -> None:
        self.release()


def _holder(fd: int) -> str:
    """The PID the holder wrote; it writes it just after locking, so wait a moment for it."""
    for _ in range(20):
        text = os.pread(fd, 32, 0).decode("ascii", "replace").strip()
        if text.isdigit():
            return text
        time.sleep(0.01)
    return "unknown"


def busy_error(folder: Path, holder: str) -> AgentError:
    """The one line for a folder another process has locked."""
    return AgentError(
        f"{folder}: in use by process {holder} (a train, test or experiment is writing it); "
        "wait for it to finish, or stop it, then try again"
    )


def lock_holder(folder: str | os.PathLike) -> str | None:
    """The PID of the process holding ``folder``'s lock, or ``None`` when nobody holds it;
    creates nothing (for a command that only reads the folder and wants to say why it is
    incomplete: a run still training has no ``model.pt`` yet)."""
    try:
        fd = os.open(Path(folder) / LOCK_NAME, os.O_RDONLY | os.O_CLOEXEC | getattr(os, "O_NOFOLLOW", 0))
    except OSError:
        return None
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            return _holder(fd)
        except OSError:
            return None
        fcntl.flock(fd, fcntl.LOCK_UN)
        return None
    finally:
        os.close(fd)
