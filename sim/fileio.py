"""Atomic file writes: write to a temporary name in the same folder, fsync, then rename.

Every writer in the project goes through these helpers, so a crash never leaves a
half-written file: a reader sees either the old file or the new one.
"""
from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Callable


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


#: Read once, at import: ``os.umask`` can only be read by setting it.
_UMASK = _umask()


def atomic_write_with(path: str | os.PathLike, write: Callable[[str], None], *, suffix: str = ".tmp") -> None:
    """Call ``write(tmp_path)`` to produce the file, then rename it over ``path``.

    ``write`` receives a temporary path in the destination folder (so the rename is atomic
    on one file system) whose name ends with ``suffix`` (for writers that choose the format
    by the name, e.g. ``pygame.image.save`` wants ``.png``). On any exception the temporary
    file is removed and ``path`` is untouched. The file gets the permissions of the file it
    replaces, or the usual ones (0666 minus the umask) for a new file.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=suffix, dir=path.parent)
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
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


def atomic_write_bytes(path: str | os.PathLike, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically."""

    def write(tmp: str) -> None:
        with open(tmp, "wb") as handle:
            handle.write(data)

    atomic_write_with(path, write)


def atomic_write_text(path: str | os.PathLike, text: str) -> None:
    """Write UTF-8 ``text`` to ``path`` atomically."""
    atomic_write_bytes(path, text.encode("utf-8"))
