"""A study's kept job folders (``DIR/jobs/job-N``): one owner at a time, and a cache, never a verdict.

A DQN job of a study on the local backend trains in its kept folder, with its checkpoint
there, so a study stopped mid-job continues where it was. Two rules hold for that folder:

- **One owner.** The process running the job holds the folder's lock (``.lock`` holds its
  PID) for the whole job. A worker left behind by a killed driver still holds it for the
  moment before it dies (``agents.study.lifeline``); the next owner waits
  :data:`LOCK_WAIT_SECONDS` for it and only then writes.
- **A cache.** Whatever is wrong with what the folder holds (``jobs/job-N`` a file, a
  damaged ``job.json``, a checkpoint truncated, edited, of other runs or of another start) is
  said in one line naming the file, and the job trains again from its start: the study's
  numbers are then those of a study that never kept anything. A checkpoint is trusted only
  when it loads into these very runs (``load_checkpoint``'s checks, a run's too) and its
  content digest, written with it, still matches.
"""

from __future__ import annotations

import os
import shutil
import sys
import time
from pathlib import Path

from agents.errors import AgentError
from agents.runs.lock import LOCK_NAME, FolderLock
from infra.names import printable

#: how long a job waits for the lock of its kept folder (a dying orphan may hold it)
LOCK_WAIT_SECONDS = 10.0
#: what every damaged-cache line ends with
RETRAIN = "the job trains again from its start"


def notice(text: str) -> None:
    """One line on stderr (a worker's stderr is the terminal's), at once."""
    print(printable(text), file=sys.stderr, flush=True)


def _remove(path: Path) -> None:
    """Remove a file, a link (not what it points to) or a folder tree."""
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path)
    else:
        path.unlink(missing_ok=True)


def empty_folder(folder: Path) -> None:
    """Delete everything in ``folder`` but its lock file (held by this process)."""
    for entry in list(folder.iterdir()):
        if entry.name != LOCK_NAME:
            _remove(entry)


def open_kept(folder: Path) -> FolderLock:
    """Take the lock of the kept job folder ``folder`` (made if missing); a file or a link
    in its place is removed first, with one line. Waits for a previous owner that is still
    ending; ``AgentError`` naming it when it does not."""
    if folder.is_symlink() or (folder.exists() and not folder.is_dir()):
        notice(f"{folder}: is not a job folder; removed, {RETRAIN}")
        _remove(folder)
    lock = FolderLock(folder, clean_temps=True, depth=2)
    deadline = time.monotonic() + LOCK_WAIT_SECONDS
    while True:
        try:
            return lock.acquire()
        except AgentError:
            if time.monotonic() >= deadline:
                raise
            time.sleep(0.1)


def check_kept_checkpoint(checkpoints: Path, specs: list) -> None:
    """Keep ``checkpoints/checkpoint.pt`` only if it is a whole checkpoint of exactly these
    runs and starts (``specs``, their carried starts already set); otherwise say so in one
    line and remove it, so the job trains from its start."""
    # torch and agents.runs: the worker imports this module at its top and times their import
    # as its start-up in execute_job
    from agents.learning.checkpoint import CHECKPOINT_NAME, load_checkpoint
    from agents.runs.jobs import checkpoint_fingerprints, trainer_for

    path = checkpoints / CHECKPOINT_NAME
    if not os.path.lexists(path):
        return
    if checkpoints.is_symlink() or not checkpoints.is_dir():
        problem = f"{checkpoints}: is not a checkpoint folder"
    else:
        trainer = trainer_for(specs)
        problem = _load_problem(trainer, checkpoints, specs, load_checkpoint, checkpoint_fingerprints)
        del trainer
    if problem is None:
        return
    notice(f"{problem.rstrip('. ')}; {RETRAIN}")
    _remove(checkpoints)


def _load_problem(trainer, checkpoints: Path, specs: list, load, fingerprints_of) -> str | None:
    """Why the checkpoint does not load into ``trainer`` (None: it does). A checkpoint written
    before the carried start was part of its identity records the plain fingerprints; it is
    taken (``job.json`` vouched for the start) and the job goes on with those."""
    fingerprints = fingerprints_of(specs)
    try:
        load(trainer, checkpoints, fingerprints, check_digest=True)
        return None
    except AgentError as exc:
        first = str(exc)
    except RecursionError:
        return f"{checkpoints / 'checkpoint.pt'}: damaged (nested too deep)"
    except Exception as exc:  # a cache: whatever else is wrong with it is damage too
        return f"{checkpoints / 'checkpoint.pt'}: damaged ({type(exc).__name__})"
    if "was made for another maze" in first:
        first = f"{checkpoints / 'checkpoint.pt'}: is a checkpoint of other runs or of another start"
        if not any(s.start_sha256 for s in specs):
            return first
    else:
        return _short(first)
    starts = [s.start_sha256 for s in specs]
    for spec in specs:
        spec.start_sha256 = None
    try:
        load(trainer, checkpoints, fingerprints_of(specs), check_digest=True)
        return None
    except Exception:
        for spec, sha in zip(specs, starts):
            spec.start_sha256 = sha
        return first


def _short(message: str) -> str:
    """A checkpoint refusal without its advice for a run folder (a kept job needs none)."""
    for cut in (
        " (delete the checkpoint",
        "; delete the checkpoint",
        "; restore run.yaml",
        "; not trained on",
    ):
        message = message.split(cut)[0]
    return message
