"""Tensor files: ``torch.save`` atomically with a full disk reported as the disk error it
is, and ``torch.load`` of tensors only with a refusal in one line.

``torch.save`` writes through the file object's ``write``; when that raises ``OSError``
(``ENOSPC`` on a full disk, ``EROFS``, ``EDQUOT``), torch's zip writer swallows it and raises
``RuntimeError: [enforce fail at inline_container.cc:...] unexpected pos 64 vs 0`` instead,
which said nothing about the disk and was a traceback. :func:`save_tensors` keeps the
first ``OSError`` the file raised and raises that one, naming the destination.

Every weights file, checkpoint and carry file is read by :func:`load_tensors`
(``weights_only=True``: a file someone hands over cannot run code). Before refusing a file
of Python objects torch warns about its pickle protocol, several lines on stderr ahead of
the program's one line; those warnings are kept off the terminal here.
"""

from __future__ import annotations

import os
import pickle
import warnings
from pathlib import Path
from typing import Any, BinaryIO

import torch

from infra.errors import AgentError
from infra.fileio import NotAFileError, atomic_write_stream, open_input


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


class TensorFileError(ValueError):
    """A file :func:`load_tensors` refused; ``str(exc)`` is the reason, short and on one line."""

    def __init__(self, reason: str, objects: bool = False):
        super().__init__(reason)
        #: True when the file holds Python objects besides tensors (else it is damaged)
        self.objects = objects


def load_tensors(handle: BinaryIO) -> Any:
    """``torch.load(handle, weights_only=True)`` onto the CPU, without torch's warnings; a read
    error is the ``OSError`` it is, anything else the file holds raises :class:`TensorFileError`."""
    import torch

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # "Detected pickle protocol 4 ..." came before each refusal
            return torch.load(handle, map_location="cpu", weights_only=True)
    except OSError:
        raise
    except pickle.UnpicklingError:
        raise TensorFileError(
            "it holds Python objects, not only tensors: refused, loading them could run code", objects=True
        ) from None
    except Exception as exc:  # torch raises many types for a damaged file
        first = str(exc).splitlines()[0][:120] if str(exc).strip() else ""
        raise TensorFileError(f"{type(exc).__name__}{': ' + first if first else ''}") from None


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
        with handle:
            data = load_tensors(handle)
    except OSError as exc:
        raise AgentError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    except TensorFileError as exc:
        if exc.objects:
            raise AgentError(
                f"{path}: holds Python objects, not only tensors; refusing to load it (it could run code)"
            ) from None
        raise AgentError(
            f"{path}: damaged or truncated, not a weights file ({str(exc).partition(':')[0]}); retrain or restore it"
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
