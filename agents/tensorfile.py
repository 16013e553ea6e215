"""``torch.save`` to a file atomically, with a full disk reported as the disk error it is.

``torch.save`` writes through the file object's ``write``; when that raises ``OSError``
(``ENOSPC`` on a full disk, ``EROFS``, ``EDQUOT``), torch's zip writer swallows it and raises
``RuntimeError: [enforce fail at inline_container.cc:...] unexpected pos 64 vs 0`` instead,
which said nothing about the disk and was a traceback. :func:`save_tensors` keeps the
first ``OSError`` the file raised and raises that one, naming the destination.
"""

from __future__ import annotations

import os
from typing import Any, BinaryIO

from sim.fileio import atomic_write_stream


class _Recorder:
    """A file object for ``torch.save`` that remembers the first ``OSError`` of ``write``."""

    def __init__(self, handle: BinaryIO):
        self.handle = handle
        self.error: OSError | None = None

    def write(self, data) -> int:
        try:
            return self.handle.write(data)
        except OSError as exc:
            self.error = self.error or exc
            raise

    def __getattr__(self, name: str) -> Any:  # flush, seek, tell: the real file's
        return getattr(self.handle, name)


def _disk_error(exc: BaseException, recorder: _Recorder | None) -> OSError | None:
    if recorder is not None and recorder.error is not None:
        return recorder.error
    seen = exc.__context__
    while seen is not None:  # torch keeps the OSError as the context of its RuntimeError
        if isinstance(seen, OSError):
            return seen
        seen = seen.__context__
    return None


def save_tensors(path: str | os.PathLike, obj: Any) -> None:
    """``torch.save(obj)`` to ``path`` atomically; a write the disk refuses raises that
    ``OSError`` (with ``filename`` the destination), the old file is kept."""
    import torch

    def write(handle: BinaryIO) -> None:
        recorder = None
        try:
            torch.save(obj, recorder := _Recorder(handle))
        except OSError:
            raise
        except Exception as exc:
            disk = _disk_error(exc, recorder)
            if disk is None:
                raise
            raise OSError(disk.errno, disk.strerror or str(disk)) from None

    atomic_write_stream(path, write)
