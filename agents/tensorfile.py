"""Tensors to and from disk: ``torch.save`` atomically, ``torch.load`` with ``weights_only=True``.

``torch.save`` writes through the file object's ``write``; when that raises ``OSError``
(``ENOSPC`` on a full disk, ``EROFS``, ``EDQUOT``), torch's zip writer swallows it and raises
``RuntimeError: [enforce fail at inline_container.cc:...] unexpected pos 64 vs 0`` instead,
which said nothing about the disk and was a traceback. :func:`save_tensors` keeps the
first ``OSError`` the file raised and raises that one, naming the destination.
"""

from __future__ import annotations

import os
import pickle
import warnings
from pathlib import Path
from typing import Any, BinaryIO

import torch

from agents.errors import AgentError
from sim.fileio import NotAFileError, atomic_write_stream, open_input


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


def save_weights(path: Path, weights: dict[str, torch.Tensor]) -> None:
    """Write a flat tensor dict with ``torch.save``, atomically."""
    clean = {k: v.detach().cpu().contiguous() for k, v in weights.items()}
    save_tensors(path, clean)


def load_weights(path: Path) -> dict[str, torch.Tensor]:
    """Read a tensor dict with ``weights_only=True``; anything else raises ``AgentError``."""
    try:  # a pipe or /dev/zero is said to be one, not "missing", and never read
        handle = open_input(path)
    except FileNotFoundError:
        raise AgentError(f"{path}: missing; the run folder has no trained weights") from None
    except NotAFileError as exc:
        raise AgentError(f"{path}: is {exc.kind}, not a weights file") from None
    except OSError as exc:
        raise AgentError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    try:
        with handle, warnings.catch_warnings():
            warnings.simplefilter("ignore")  # torch warns about pickle protocols before refusing
            data = torch.load(handle, map_location="cpu", weights_only=True)
    except pickle.UnpicklingError:
        raise AgentError(
            f"{path}: holds Python objects, not only tensors; refusing to load it (it could run code)"
        ) from None
    except Exception as exc:  # torch raises many types for damaged files
        raise AgentError(
            f"{path}: damaged or truncated, not a weights file ({type(exc).__name__}); retrain or restore it"
        ) from None
    if not isinstance(data, dict) or not all(
        isinstance(k, str) and isinstance(v, torch.Tensor) for k, v in data.items()
    ):
        raise AgentError(f"{path}: must hold a flat dict of tensors")
    for name, tensor in data.items():  # NaN or infinite weights were tested without a word
        if tensor.is_floating_point() and not bool(torch.isfinite(tensor).all()):
            raise AgentError(
                f"{path}: tensor {name!r} holds NaN or infinite values; the weights are damaged (retrain or restore them)"
            )
    return data
