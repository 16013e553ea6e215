"""Atomic file writes: write to a temporary name in the same folder, fsync, then rename.

Every writer in the project goes through these helpers, so a crash never leaves a
half-written file: a reader sees either the old file or the new one. A write that fails (a
full disk, a read-only file system, no permission) raises ``OSError`` whose ``filename`` is
the destination, leaves the old file as it was and removes the temporary file.

Where a file may be written at all (inside the folder a command was given, through no link,
never into a shipped folder) is ``infra.confine``'s rule; the writers here apply it.

Inputs are opened with :func:`open_input`, which refuses anything but a regular file (a
pipe would block the reader forever, ``/dev/zero`` would never end) with an ``OSError``
that says what the path is.
"""

from __future__ import annotations

import errno
import os
import re
import stat
import tempfile
from pathlib import Path
from typing import BinaryIO, Callable

from infra.confine import check_path

#: Temporary names ``atomic_write_with`` makes: ``.<name>.<8 random characters><suffix>``.
TEMP_NAME = re.compile(r"^\..+\.[A-Za-z0-9_]{8}\.tmp(\.[A-Za-z0-9]+)?$")


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


#: Read once, at import: ``os.umask`` can only be read by setting it.
_UMASK = _umask()


def _stage(path: Path, write: Callable[[str], None], suffix: str) -> str:
    """Produce the file with ``write(tmp)`` under a temporary name beside ``path``, fsynced and
    with the permissions ``path`` will have; returns the temporary name. On any exception
    the temporary file is removed (an ``OSError`` then names ``path``). A link below the
    folder the command was given, or a shipped folder, is refused first (``infra.confine``)."""
    check_path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=suffix, dir=path.parent)
    except OSError as exc:
        raise _naming(exc, path) from None
    os.close(fd)
    try:
        # mkstemp creates 0600 files: without this every saved maze or run was private
        try:
            mode = path.stat().st_mode & 0o7777
        except OSError:
            mode = 0o666 & ~_UMASK
        os.chmod(tmp, mode)
        write(tmp)
        with open(tmp, "rb+") as handle:
            os.fsync(handle.fileno())
    except BaseException as exc:
        _discard(tmp)
        if isinstance(exc, OSError):
            _naming(exc, path)
        raise
    return tmp


def _discard(tmp: str) -> None:
    try:
        os.unlink(tmp)
    except OSError:
        pass


def atomic_write_with(path: str | os.PathLike, write: Callable[[str], None], *, suffix: str = ".tmp") -> None:
    """Call ``write(tmp_path)`` to produce the file, then rename it over ``path``.

    ``write`` receives a temporary path in the destination folder (so the rename is atomic
    on one file system) whose name ends with ``suffix`` (for writers that choose the format
    by the name, e.g. ``pygame.image.save`` wants ``.png``). On any exception the temporary
    file is removed and ``path`` is untouched. The file gets the permissions of the file it
    replaces, or the usual ones (0666 minus the umask) for a new file.
    """
    path = Path(path)
    tmp = _stage(path, write, suffix)
    try:
        os.replace(tmp, path)
    except BaseException as exc:
        _discard(tmp)
        if isinstance(exc, OSError):
            _naming(exc, path)
        raise


def _write_bytes(data: bytes) -> Callable[[str], None]:
    def write(tmp: str) -> None:
        with open(tmp, "wb") as handle:
            handle.write(data)

    return write


def atomic_write_all(files: list[tuple[str | os.PathLike, bytes]]) -> None:
    """Write several files as a set: every one is written under a temporary name first, and
    only when all of them are on disk are they renamed, in the order given (put the file
    that marks the set complete last). A write that fails (a full disk) leaves every old
    file as it was, so a reader never finds a new file beside an old one."""
    staged: list[tuple[str, Path]] = []
    try:
        for path, data in files:
            path = Path(path)
            staged.append((_stage(path, _write_bytes(data), ".tmp"), path))
        for tmp, path in staged:
            try:
                os.replace(tmp, path)
            except OSError as exc:
                raise _naming(exc, path) from None
    except BaseException:
        for tmp, _path in staged:
            _discard(tmp)
        raise


def _naming(exc: OSError, path: Path) -> OSError:
    """The same error, naming the destination instead of a temporary name or nothing (a
    failed ``write`` names no file)."""
    exc.filename, exc.filename2 = str(path), None
    return exc


def atomic_write_stream(
    path: str | os.PathLike, write: Callable[[BinaryIO], None], *, suffix: str = ".tmp"
) -> None:
    """Like :func:`atomic_write_with`, but ``write`` gets an open binary file: every write
    goes through Python, so a full disk is an ``OSError`` here (``torch.save`` still hides
    it behind a ``RuntimeError`` of its own: ``infra.tensorfile.save_tensors`` undoes that)."""

    def to_file(tmp: str) -> None:
        with open(tmp, "wb") as handle:
            write(handle)

    atomic_write_with(path, to_file, suffix=suffix)


def atomic_write_bytes(path: str | os.PathLike, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically."""
    atomic_write_stream(path, lambda handle: handle.write(data))


def atomic_write_text(path: str | os.PathLike, text: str) -> None:
    """Write UTF-8 ``text`` to ``path`` atomically."""
    atomic_write_bytes(path, text.encode("utf-8"))


def remove_stale_temps(folder: str | os.PathLike, depth: int = 2) -> list[Path]:
    """Delete the temporary files a killed writer left in ``folder`` and its subfolders (down
    to ``depth`` levels); returns what was removed. Call it only while holding the folder's
    lock, so no live writer's temporary file is touched."""
    removed: list[Path] = []
    folder = Path(folder)
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return removed
    for entry in entries:
        try:
            if entry.is_dir(follow_symlinks=False):
                if depth > 0:
                    removed += remove_stale_temps(entry.path, depth - 1)
            elif entry.is_file(follow_symlinks=False) and TEMP_NAME.match(entry.name):
                os.unlink(entry.path)
                removed.append(Path(entry.path))
        except OSError:
            continue
    return removed


class NotAFileError(OSError):
    """An input path that is not a regular file; ``kind`` says what it is ("a pipe")."""

    def __init__(self, kind: str, path: str):
        super().__init__(errno.EINVAL, f"is {kind}, not a file", path)
        self.kind = kind


def regular_file_problem(mode: int) -> str | None:
    """What a file of this ``st_mode`` is when it is not a regular file ("a pipe"), else ``None``."""
    if stat.S_ISREG(mode):
        return None
    if stat.S_ISDIR(mode):
        return "a folder"
    if stat.S_ISFIFO(mode):
        return "a pipe"
    if stat.S_ISSOCK(mode):
        return "a socket"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    return "not a regular file"


def open_input(path: str | os.PathLike) -> BinaryIO:
    """Open ``path`` for reading in binary mode, refusing anything but a regular file.

    Opened non-blocking, so a pipe without a writer cannot hang us, and checked on the open
    descriptor (no gap between the check and the read). Missing files raise
    ``FileNotFoundError``; anything else that is not a regular file :class:`NotAFileError`.
    """
    fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
    try:
        problem = regular_file_problem(os.fstat(fd).st_mode)
        if problem is not None:
            raise NotAFileError(problem, str(path))
        if hasattr(os, "set_blocking"):
            os.set_blocking(fd, True)
        return os.fdopen(fd, "rb")
    except BaseException:
        os.close(fd)
        raise


def read_input_bytes(path: str | os.PathLike, limit: int | None = None) -> bytes:
    """The bytes of the regular file ``path`` (see :func:`open_input`); with ``limit``, at
    most ``limit + 1`` bytes are read, so the caller can tell a file that is too large."""
    with open_input(path) as handle:
        return handle.read() if limit is None else handle.read(limit + 1)
