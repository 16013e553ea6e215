"""Resuming a study: which runs are finished, and which jobs are still to do.

A run is finished when its ``test.json`` is valid (the expected keys, algo, maze, seed and
test episode count) beside a ``run.yaml`` whose settings equal the config's. Finished runs are
skipped. A batch with some members finished trains only its unfinished members: a run trains
bit for bit as it would alone or in any batch (one generator per run for every draw), so a
study killed and restarted ends with exactly the numbers of an uninterrupted one.
"""

from __future__ import annotations

import json

from agents.learning.config import settings_identity
from agents.runs.evaluate import RESULT_KEYS
from agents.runs.folder import RUN_YAML_LIMIT, run_fingerprint
from agents.study.packing import Job
from agents.study.plan import PlannedRun
from infra.fileio import read_input_bytes
from infra.yamlsafe import read_yaml
from sim.maze import Maze, MazeError

#: the files of a finished run beside ``test.json`` and ``run.yaml``
RUN_FILES = ("model.pt", "metrics.csv", "train.json", "test_episodes.json")


def run_is_finished(run: PlannedRun) -> bool:
    """True when the run's folder holds a valid ``test.json`` for exactly this run: the same
    settings and seed, and the same maze content (an edited grid under the same name is a
    new run), checked against the fingerprint ``run.yaml`` records when it has one.

    ``run.yaml`` is read with the project's one YAML reader: a damaged or hostile one (``!!int``,
    ``!!bool maybe``, deep nesting) makes the run unfinished, never an exception."""
    folder = run.out_dir
    try:
        test = json.loads(read_input_bytes(folder / "test.json", 64 << 20))
        meta = read_yaml(folder / "run.yaml", RUN_YAML_LIMIT, "a run.yaml").data
    except (OSError, ValueError, RecursionError):  # YamlFileError is a ValueError
        return False
    return (
        _test_is_of(test, run)
        and _meta_is_of(meta, run)
        and all((folder / name).is_file() for name in RUN_FILES)
    )


def _test_is_of(test: object, run: PlannedRun) -> bool:
    """``test.json`` holds every summary key, for this run's algorithm, maze, seed and test size."""
    if not isinstance(test, dict) or not all(k in test for k in RESULT_KEYS):
        return False
    key = (test.get("algo"), test.get("maze"), test.get("seed"), test.get("episodes"))
    return key == (run.algo, run.maze.name, run.seed, run.test_episodes)


def _meta_is_of(meta: object, run: PlannedRun) -> bool:
    """``run.yaml`` records this run's settings, seed, start, fingerprint and maze."""
    if (
        not isinstance(meta, dict)
        or not isinstance(meta.get("config"), dict)
        or settings_identity(meta["config"]) != run.config.identity()
        or meta.get("seed") != run.seed
        or meta.get("started_from") != run.started_from
    ):
        return False
    recorded = meta.get("fingerprint")  # runs written before fingerprints have none
    if recorded is not None and recorded != run_fingerprint(run.maze, run.config, run.seed):
        return False
    try:
        return Maze.from_dict(meta.get("maze"), source=str(run.out_dir / "run.yaml")) == run.maze
    except (MazeError, RecursionError, TypeError, ValueError):
        return False


def schedule(jobs: list[Job], finished: set[str] | frozenset[str]) -> tuple[list[Job], set[int]]:
    """(the jobs to start now, the indices of the jobs to start when the one before them ends).

    A job is to do when one of its runs is not finished. A chain resumes at its first stage
    that is not finished, and every later stage of it is trained again after it (each depends
    on the ones before), finished or not."""
    ready, waiting = [], set()
    for job in jobs:
        if job.chain and job.after is not None:
            continue  # reached from the chain's first stage below
        if not job.chain:
            if any(r.name not in finished for r in job.runs):
                ready.append(job)
            continue
        stage = job
        while stage is not None and all(r.name in finished for r in stage.runs):
            stage = jobs[stage.then] if stage.then is not None else None
        if stage is None:
            continue
        ready.append(stage)
        while stage.then is not None:
            stage = jobs[stage.then]
            waiting.add(stage.index)
    ready.sort(key=lambda job: (-job.cost, job.index))
    return ready, waiting


#: what a sequential-protocol run records of its start and carry (written by the study's worker)
CARRIED_FILE = "carried.json"


def _sha256(path, cache: dict) -> str | None:
    """The sha256 of a file (None when it cannot be read), each file read once per call."""
    import hashlib

    if path not in cache:
        try:
            digest = hashlib.sha256()
            with open(path, "rb") as handle:
                for block in iter(lambda: handle.read(1 << 20), b""):
                    digest.update(block)
            cache[path] = digest.hexdigest()
        except OSError:
            cache[path] = None
    return cache[path]


def _carried(run: PlannedRun) -> dict:
    """The run's ``carried.json``; {} when it has none (written before it was recorded) or a damaged one."""
    try:
        data = json.loads(read_input_bytes(run.out_dir / CARRIED_FILE, 1 << 16))
    except (OSError, ValueError, RecursionError):
        return {}
    return data if isinstance(data, dict) else {}


def broken_links(runs: list[PlannedRun], finished: set[str]) -> list[tuple[str, str]]:
    """The finished runs of a sequential study whose chain link is not whole, with why:
    a run a later maze starts from must hold its ``carry.pt``, the one it wrote; a run that
    started from another must have started from what that run's ``carry.pt`` holds now (both
    by sha256, as ``carried.json`` records; a run written before it has only the first check).
    Such a run is not finished: it is trained again, and every later stage of its chain."""
    cache: dict = {}
    hands_on = {r.started_from for r in runs if r.started_from}
    if not hands_on:
        return []
    by_name = {r.name: r for r in runs}
    broken: list[tuple[str, str]] = []
    for run in runs:  # maze by maze: a stage before the runs that start from it
        if run.name not in finished:
            continue
        record = _carried(run)
        carry = run.out_dir / "carry.pt"
        problem = None
        if run.name in hands_on:
            if not carry.is_file():
                problem = "its carry.pt (what the next maze starts from) is missing"
            elif record.get("carry_sha256") not in (None, _sha256(carry, cache)):
                problem = "its carry.pt is not the one it wrote"
        before = by_name.get(run.started_from) if run.started_from else None
        whole = before is not None and before.name in finished and before.name not in dict(broken)
        if problem is None and whole and record.get("start_sha256"):
            if record["start_sha256"] != _sha256(before.out_dir / "carry.pt", cache):
                problem = f"it started from another file than {before.name}/carry.pt holds now"
        if problem is not None:
            broken.append((run.name, problem))
    return broken
