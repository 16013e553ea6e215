"""The one rule for every file the program writes or removes: it lives inside the folder the
command was given, reached without following a link, and never inside a shipped folder.

A command registers the folder it was given as a *root* (``FolderLock`` does it for every
folder a command locks; a study worker for the study folder of its kept job). Every write
and removal then goes through :func:`check_path` (the atomic writers of ``infra.fileio`` call
it, and :func:`make_dirs`, :func:`remove_file`, :func:`remove_tree` here), which looks at each
component of the path below its root with ``lstat``: a symbolic link there is refused with
one line naming it (:class:`LinkError`), so a run or study folder someone hands over (tar and
zip keep links) cannot send a write or an ``rmtree`` anywhere else. The root itself may be a
link: the user named it. Lock files are opened with ``O_NOFOLLOW`` (``agents.runs.lock``).

Shipped folders (the project's ``saves/agents/`` and ``saves/mazes/paper/``) are read-only to
every command, whatever path reaches them (:class:`ShippedError`): a folder is *shipped* by
where it is, not by a marker file, so a copy of it (``cp -r saves/agents/seeing-10x10
my-agent``) is an ordinary folder to train further. Only ``python -m agents.runs.shipped``
(``make seeing-agent``) writes there, inside :func:`shipping`.
"""

from __future__ import annotations

import contextlib
import errno
import functools
import os
import shutil
import stat
from pathlib import Path
from typing import Iterator

from infra.paths import data_root

#: the folders the running commands were given (absolute, not resolved: a link at a root is the user's)
_ROOTS: list[str] = []
#: > 0 while ``shipping()`` lets the shipped folders be written
_SHIPPING = 0


class WriteRefused(OSError):
    """A write or removal this rule refuses (not a disk error: nothing to make room for)."""


class LinkError(WriteRefused):
    """A symbolic link below the folder a command writes: ``filename`` is the link."""

    def __init__(self, link: str | os.PathLike):
        super().__init__(
            errno.ELOOP,
            "is a symbolic link inside the folder being written; the program never writes or "
            "deletes through a link: remove the link (or give another folder)",
            str(link),
        )


class ShippedError(WriteRefused):
    """A write into a folder that ships with the program: ``filename`` is the shipped folder."""

    def __init__(self, folder: str | os.PathLike, hint: str):
        super().__init__(
            errno.EROFS, f"ships with the program and is read-only to every command; {hint}", str(folder)
        )


def _project_roots() -> list[Path]:
    """Where the shipped data is: this checkout, and the installed data folder if there is one."""
    roots = [Path(__file__).resolve().parent.parent]
    try:
        root = data_root()
    except Exception:  # a broken installation must not stop a command that writes elsewhere
        return roots
    return roots if root.resolve() == roots[0] else [*roots, root]


@functools.lru_cache(maxsize=1)
def shipped_folders() -> tuple[tuple[Path, str], ...]:
    """The read-only folders (resolved) and the hint each refusal gives."""
    folders = []
    for root in _project_roots():
        agents = Path(os.path.realpath(root / "saves" / "agents"))
        mazes = Path(os.path.realpath(root / "saves" / "mazes" / "paper"))
        folders.append((agents, "agent"))
        folders.append((mazes, "maze"))
    return tuple(folders)


def _shown(path: Path) -> str:
    """``path`` relative to the current folder when it is below it (shorter in a message)."""
    try:
        return str(path.relative_to(Path.cwd().resolve()))
    except (ValueError, OSError):
        return str(path)


def _shipped_hint(kind: str, inside: str) -> str:
    if kind == "agents":  # a new name under saves/agents
        return "it holds only the shipped agents: give another --out"
    if kind == "agent":
        return (
            f"to train it yourself, copy it first: cp -r {inside} my-agent, then python main.py "
            "train --resume my-agent (its run.yaml's recipe, from episode 0); its tests go to any other --out"
        )
    return f"copy the maze to change it (cp {inside}/NAME.yaml my-maze.yaml), or write to another --out"


def check_shipped(path: str | os.PathLike) -> None:
    """Raise :class:`ShippedError` when ``path`` (followed through any link) is inside a shipped folder."""
    if _SHIPPING:
        return
    real = Path(os.path.realpath(path))
    for folder, kind in shipped_folders():
        if real == folder or folder in real.parents:
            # the shipped item itself (saves/agents/seeing-10x10) is what the user can copy
            inside = folder if real == folder else folder / real.relative_to(folder).parts[0]
            agent = kind == "agent" and os.path.isfile(inside / "run.yaml")
            shown = _shown(inside if agent else folder)
            raise ShippedError(shown, _shipped_hint(kind if agent or kind == "maze" else "agents", shown))


def _root_of(path: str) -> str | None:
    """The longest registered root that ``path`` (absolute) is in, or None."""
    best = None
    for root in _ROOTS:
        if (path == root or path.startswith(root.rstrip(os.sep) + os.sep)) and (
            best is None or len(root) > len(best)
        ):
            best = root
    return best


def check_path(path: str | os.PathLike) -> None:
    """Raise when writing or removing ``path`` would follow a link below its root (``LinkError``
    naming the link) or reach into a shipped folder (``ShippedError``). Components that do not
    exist yet are fine: whatever makes them makes real folders."""
    check_shipped(path)
    absolute = os.path.abspath(path)
    root = _root_of(absolute)
    if root is None:
        return
    current = root
    for part in Path(os.path.relpath(absolute, root)).parts:
        if part == os.curdir:
            continue
        current = os.path.join(current, part)
        try:
            mode = os.lstat(current).st_mode
        except FileNotFoundError:
            return
        except OSError:
            return  # a name too long, no permission: the write itself says so
        if stat.S_ISLNK(mode):
            raise LinkError(current)


@contextlib.contextmanager
def confined_to(folder: str | os.PathLike) -> Iterator[None]:
    """While inside, writes below ``folder`` follow no link (see :func:`check_path`)."""
    add_root(folder)
    try:
        yield
    finally:
        remove_root(folder)


def add_root(folder: str | os.PathLike) -> None:
    """Register ``folder`` as a folder a command was given (undo with :func:`remove_root`)."""
    _ROOTS.append(os.path.abspath(folder))


def remove_root(folder: str | os.PathLike) -> None:
    """Undo one :func:`add_root` of ``folder``."""
    with contextlib.suppress(ValueError):
        _ROOTS.remove(os.path.abspath(folder))


@contextlib.contextmanager
def shipping() -> Iterator[None]:
    """Lift the shipped folders' read-only rule (only for shipping an agent)."""
    global _SHIPPING
    _SHIPPING += 1
    try:
        yield
    finally:
        _SHIPPING -= 1


def make_dirs(path: str | os.PathLike) -> None:
    """``mkdir -p path``, refused through a link below its root or into a shipped folder."""
    check_path(path)
    os.makedirs(path, exist_ok=True)


def remove_file(path: str | os.PathLike) -> None:
    """Delete the file ``path`` (nothing when missing), never through a link."""
    check_path(path)
    try:
        os.unlink(path)
    except FileNotFoundError:
        pass


def remove_tree(path: str | os.PathLike, quiet: bool = False) -> None:
    """Delete the folder ``path`` and everything in it (what cannot be deleted is left, as
    ``rmtree(ignore_errors=True)`` does), never through a link: a link at ``path`` or above it
    (below its root) is refused, and the links inside are removed, not followed (``rmtree``'s
    descriptor-based walk on this platform). ``quiet``: a refusal removes nothing and raises
    nothing (a clean-up in a ``finally`` that must not hide the error being raised)."""
    try:
        check_path(path)
        try:
            mode = os.lstat(path).st_mode
        except OSError:
            return
        if stat.S_ISLNK(mode):
            raise LinkError(path)
    except WriteRefused:
        if quiet:
            return
        raise
    shutil.rmtree(path, ignore_errors=True)
