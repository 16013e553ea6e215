"""The worker side of a study: a job as plain data, trained and tested in a scratch folder.

A job trains into a scratch folder and returns the run folders as bytes; the driver writes
them into ``DIR/runs/`` with ``test.json`` last, each file atomic, so a run folder is never
seen finished while half-written, and workers on other machines need no shared disk.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import socket
import tempfile
import time
from pathlib import Path
from typing import Any

from agents.errors import AgentError
from agents.learning.config import AgentConfig
from agents.runs.lock import LOCK_NAME
from agents.study.kept import RETRAIN, check_kept_checkpoint, empty_folder, notice, open_kept
from agents.study.lifeline import stop_if_orphaned
from agents.study.packing import Job
from agents.threads import inherited_threads, use_threads
from infra.confine import add_root, make_dirs, remove_file, remove_root, remove_tree
from infra.fileio import atomic_write_bytes, atomic_write_text, read_input_bytes
from sim.maze import Maze

#: a job's scratch folder in the temp folder: ``ddqna-job-<worker pid>-<random>``
SCRATCH_PREFIX = "ddqna-job-"
#: episodes (of any run) between a kept job's checkpoints: at most this much training is lost
#: when a study is stopped mid-job (a DDQN stage under ``stay`` can run for hours)
JOB_CHECKPOINT_EVERY = 100
#: where a study on the local backend keeps its DQN jobs while they train (``DIR/jobs/job-<index>``),
#: with their checkpoints: a study stopped mid-job continues from there
KEPT_JOBS_DIR = "jobs"
#: what a kept job folder was made for: its runs' names and fingerprints, in payload order
KEPT_JOB_FILE = "job.json"
#: a sequential-protocol run's record of what it started from and hands on (``_carried_record``)
CARRIED_FILE = "carried.json"


def job_payload(job: Job, skip: set[str] | frozenset[str] = frozenset()) -> dict[str, Any]:
    """Plain data for a worker (no paths of this machine inside); runs named in ``skip`` (the
    finished ones) are left out. A run of the sequential protocol carries the files it starts
    from (``start``: its previous run's ``carry.pt``, or ``model.pt``, read now) and whether it
    hands on in turn (``keep_carry``)."""
    items = []
    for r in job.runs:
        if r.name in skip:
            continue
        item = {
            "name": r.name,
            "maze": r.maze.to_dict(),
            "config": r.config.to_dict(),
            "seed": r.seed,
            "test_episodes": r.test_episodes,
        }
        if r.test_modes:  # only when asked, so a study without them sends what it always sent
            item["test_modes"] = list(r.test_modes)
        if r.started_from:
            before = r.out_dir.parent / r.started_from
            name = "carry.pt" if (before / "carry.pt").is_file() else "model.pt"
            item["start"] = {
                "from": r.started_from,
                "name": name,
                "bytes": read_input_bytes(before / name, 1 << 30),
            }
        if job.then is not None:
            item["keep_carry"] = True
        items.append(item)
    return {"job": job.index, "kind": job.kind, "runs": items, "cost": job.cost}


class _EpisodeReporter:
    """Training progress of a job for the driver's bar: ``(job, {run: episodes done})`` put
    on ``queue`` at most every ``interval`` seconds (never changes what is trained)."""

    def __init__(self, queue: Any, job: int, names: list[str], interval: float = 1.0):
        self.queue, self.job, self.names, self.interval = queue, job, names, interval
        self.done = [0] * len(names)
        self.last = time.perf_counter()

    def __call__(self, index: int, _record: dict[str, Any]) -> None:
        self.done[index] += 1
        now = time.perf_counter()
        if now - self.last >= self.interval:
            self.last = now
            self.flush()

    def flush(self) -> None:
        """Put the episodes done so far on the queue."""
        try:
            self.queue.put((self.job, dict(zip(self.names, self.done))))
        except Exception:  # the bar is decoration: a closed queue must not fail the job
            pass


def remove_scratch(pids: list[int]) -> None:
    """Delete the scratch folders of these (stopped) worker processes: a worker terminated
    mid-job never reaches its own clean-up."""
    root = Path(tempfile.gettempdir())
    for pid in pids:
        for folder in root.glob(f"{SCRATCH_PREFIX}{int(pid)}-*"):
            shutil.rmtree(folder, ignore_errors=True)


def execute_job(payload: dict[str, Any], progress_queue: Any = None) -> dict[str, Any]:
    """Train and test one job in a scratch folder; return every run folder's files as bytes.

    Runs in a worker process or a Ray task; uses one torch thread (the networks are tiny and
    the workers already use every core). With ``progress_queue`` (anything with ``put``),
    training progress is reported to the driver about once a second.
    """
    started = time.perf_counter()

    # imported here, not at the top, so a spawned worker's start-up is timed (import_seconds)
    from agents.runs.jobs import RunSpec, run_jobs

    use_threads(inherited_threads())
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot  # noqa: F401  (the run plots need it; time it as start-up)

    if payload["kind"] == "sb3":
        import agents.baselines.sb3  # noqa: F401  (stable-baselines3: SB3 jobs only; timed as start-up)
    import_seconds = time.perf_counter() - started  # only the first job of a worker pays it
    kept = payload.get("keep_dir") if payload["kind"] == "dqn" else None
    scratch = Path(kept) if kept else Path(tempfile.mkdtemp(prefix=f"{SCRATCH_PREFIX}{os.getpid()}-"))
    keep = False  # a kept job folder stopped or failed mid-training holds the checkpoint to resume from
    lock = None  # a kept job folder's lock: this process owns the job's files now
    # a kept job is written below the study folder (DIR/jobs/job-N): no link there is followed
    root = Path(kept).parent.parent if kept else scratch
    add_root(root)
    try:
        specs = []
        for item in payload["runs"]:
            maze = Maze.from_dict(item["maze"], source=f"job {payload['job']}: maze")
            config = AgentConfig.from_dict(item["config"], source=f"job {payload['job']}: config")
            specs.append(
                RunSpec(
                    maze=maze,
                    config=config,
                    seed=int(item["seed"]),
                    out_dir=scratch / item["name"],
                    test_episodes=int(item["test_episodes"]),
                    test_modes=tuple(item.get("test_modes", ())),
                )
            )
        reporter = (
            _EpisodeReporter(progress_queue, payload["job"], [item["name"] for item in payload["runs"]])
            if progress_queue is not None
            else None
        )
        if kept:
            lock = open_kept(scratch)
        checkpoints = _kept_checkpoints(scratch, specs, payload["runs"]) if kept else None
        _starts(payload, specs, scratch)
        if checkpoints is not None:
            check_kept_checkpoint(checkpoints, specs)
        stop_if_orphaned()  # the driver is gone: write nothing more
        summaries = run_jobs(
            specs,
            _owned(reporter),
            checkpoint_dir=checkpoints,
            checkpoint_every=int(payload.get("checkpoint_every", JOB_CHECKPOINT_EVERY)),
        )
        runs: dict[str, dict[str, bytes]] = {}
        train_seconds: dict[str, float] = {}
        for spec, item in zip(specs, payload["runs"]):
            files = {}
            for file in sorted(spec.out_dir.rglob("*")):
                if file.is_file():
                    files[file.relative_to(spec.out_dir).as_posix()] = file.read_bytes()
            carried = _carried_record(item, files)
            if carried:
                files[CARRIED_FILE] = carried
            runs[item["name"]] = files
            try:
                train_seconds[item["name"]] = float(json.loads(files["train.json"])["wall_seconds"])
            except (KeyError, ValueError, TypeError):
                train_seconds[item["name"]] = 0.0
        return {
            "job": payload["job"],
            "kind": payload["kind"],
            "runs": runs,
            "summaries": summaries,
            "seconds": time.perf_counter() - started,
            "train_seconds": train_seconds,
            "import_seconds": import_seconds,
            "pid": os.getpid(),
            "host": socket.gethostname(),
        }
    except BaseException:
        # stopped, or failed after training for a while: its last checkpoint is what a re-run
        # continues from (the next owner checks it before trusting it)
        keep = bool(kept)
        raise
    finally:
        if not keep and (lock is not None or not kept):  # done: its runs are in the result
            remove_tree(scratch, quiet=True)
        if lock is not None:
            lock.release()
        remove_root(root)


def _carried_record(item: dict[str, Any], files: dict[str, bytes]) -> bytes | None:
    """``carried.json`` of a sequential-protocol run: the sha256 of the file it started from
    and of the ``carry.pt`` it hands on, so a resumed study checks both by content
    (``agents.study.resume.broken_links``); None for a run that neither starts from nor hands on."""
    record = {}
    if item.get("start"):
        record["started_from"] = str(item["start"]["from"])
        record["start_sha256"] = hashlib.sha256(item["start"]["bytes"]).hexdigest()
    if "carry.pt" in files:
        record["carry_sha256"] = hashlib.sha256(files["carry.pt"]).hexdigest()
    return json.dumps(record).encode() if record else None


def _owned(reporter: Any) -> Any:
    """The per-episode callback of a job: it ends a worker whose driver is gone before the
    episode's checkpoint is written (``agents.study.lifeline``), then reports progress."""

    def episode(index: int, record: dict[str, Any]) -> None:
        stop_if_orphaned()
        if reporter is not None:
            reporter(index, record)

    return episode


def _kept_checkpoints(folder: Path, specs: list, items: list[dict[str, Any]]) -> Path:
    """The checkpoint folder of a kept job folder; the folder is emptied first unless it was
    made for exactly these runs (names, settings, mazes, seeds and, for a run that starts from
    a carried run, the sha256 of the carried file), so a job never continues another's
    training or keeps its files."""
    from agents.runs.folder import run_fingerprint  # loaded and timed as start-up in execute_job

    made_for = []
    for spec, item in zip(specs, items):  # ``items``: the payload's runs, in the specs' order
        entry = [spec.out_dir.name, run_fingerprint(spec.maze, spec.config, spec.seed)]
        if item.get("start"):  # two stages of one maze and seed differ only in what they start from
            entry.append(hashlib.sha256(item["start"]["bytes"]).hexdigest())
        made_for.append(entry)
    record = folder / KEPT_JOB_FILE
    try:
        same = json.loads(read_input_bytes(record, 1 << 20)) == made_for
        why = "was made for other runs or another start"
    except FileNotFoundError:
        same, why = False, None  # a new job folder
    except (OSError, ValueError, RecursionError) as exc:  # nested 200 000 deep: RecursionError
        same, why = False, f"cannot be read ({getattr(exc, 'strerror', None) or type(exc).__name__})"
    if not same:
        make_dirs(folder)  # made by its lock already, unless called on its own
        if why and any(entry.name != LOCK_NAME for entry in folder.iterdir()):
            notice(f"{record}: {why}; {RETRAIN}")
        empty_folder(folder)  # its lock stays: this process holds it
        atomic_write_text(record, json.dumps(made_for))
    return folder / "checkpoint"


def _starts(payload: dict[str, Any], specs: list, scratch: Path) -> None:
    """Sequential-protocol runs of a payload start from the files it carries (``job_payload``)."""
    from agents.runs.jobs import start_from_folder  # loaded and timed as start-up in execute_job

    for spec, item in zip(specs, payload["runs"]):
        spec.keep_carry = bool(item.get("keep_carry"))
        start = item.get("start")
        if start:
            folder = scratch / "start" / str(start["from"])
            make_dirs(folder)  # a kept job folder has it from before
            atomic_write_bytes(folder / start["name"], start["bytes"])
            start_from_folder(spec, folder, str(start["from"]))
            spec.start_sha256 = hashlib.sha256(start["bytes"]).hexdigest()


def write_run_files(folder: Path, files: dict[str, bytes]) -> None:
    """Write a run folder returned by a job: any old ``test.json`` goes first, the new one last."""
    make_dirs(folder)
    remove_file(folder / "test.json")
    last = ("test_episodes.json", "test.json")
    for rel in sorted(files, key=lambda r: (r in last, last.index(r) if r in last else 0, r)):
        target = folder / rel
        if not target.resolve().is_relative_to(folder.resolve()):
            raise AgentError(f"job returned a file outside its run folder: {rel!r}")
        make_dirs(target.parent)
        atomic_write_bytes(target, files[rel])
