"""Running a study: plan it, skip what is finished, run the rest on a backend, keep a journal.

``run_study`` expands the config into runs (``agents.study.plan``), packs them into jobs
(``agents.study.packing``), leaves out the finished ones (``agents.study.resume``) and hands the
rest to a backend (``agents.study.backends``). Every finished job's run folders are written by
the driver; ``DIR/study.json`` (:class:`StudyJournal`) records the wall time of every session
and the worker time of every job, split by algorithm.
"""

from __future__ import annotations

import json
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

from agents.errors import AgentError
from agents.learning.memory import check_training_memory
from agents.runs.folder import write_json
from agents.study.backends import default_workers, run_local, run_ray
from agents.study.config import Study
from agents.study.packing import Job, pack
from agents.study.plan import PlannedRun, expand
from agents.study.resume import broken_links, run_is_finished, schedule
from agents.study.retest import retest_finished
from agents.study.worker import KEPT_JOBS_DIR, job_payload, write_run_files
from infra.confine import make_dirs
from infra.fileio import read_input_bytes
from infra.names import printable

STUDY_FORMAT = "ddqna-study/1"
#: a run's share of its progress bar that training fills; its test and files fill the rest
TRAINING_SHARE = 0.95


@dataclass
class StudyOutcome:
    """What ``run_study`` did."""

    runs: list[PlannedRun]
    jobs: list[Job]
    done: int
    skipped: int
    failures: list[tuple[int, str]]
    wall_seconds: float
    study_json: Path


def time_split(job_records: list[dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """Worker seconds per algorithm over every job executed, in every session (shares sum to 1)."""
    split: dict[str, dict[str, Any]] = {}
    for record in job_records:
        algo = "+".join(record["algos"])
        entry = split.setdefault(
            algo, {"jobs": 0, "runs": 0, "job_seconds": 0.0, "train_seconds": 0.0, "import_seconds": 0.0}
        )
        entry["jobs"] += 1
        entry["runs"] += len(record["written"])
        entry["job_seconds"] += record["seconds"]
        entry["train_seconds"] += record["train_seconds"]
        entry["import_seconds"] += record.get("import_seconds", 0.0)
    total = sum(e["job_seconds"] for e in split.values()) or 1.0
    for entry in split.values():
        # the rest of a job's time: testing, plots, files
        entry["test_and_files_seconds"] = max(
            0.0, entry["job_seconds"] - entry["train_seconds"] - entry["import_seconds"]
        )
        entry["share"] = entry["job_seconds"] / total
    return dict(sorted(split.items(), key=lambda kv: -kv[1]["job_seconds"]))


class StudyJournal:
    """``DIR/study.json``: every session of the study and every job it executed, rewritten
    (atomically) after each job, so a killed study still says where its time went."""

    def __init__(
        self, path: Path, study: Study, runs: list[PlannedRun], jobs: list[Job], finished: set[str], **session
    ):
        self.path, self.study, self.runs, self.jobs, self.finished = path, study, runs, jobs, finished
        state = self._read(path)
        self.sessions: list[dict[str, Any]] = state.get("sessions", [])
        self.job_records: list[dict[str, Any]] = state.get("jobs", [])
        self.session = {
            "started": time.strftime("%Y-%m-%dT%H:%M:%S"),
            "finished": None,
            **session,
            "runs_skipped": len(finished),
            "runs_done": 0,
            "jobs_done": 0,
            "wall_seconds": 0.0,
            "failures": 0,
        }
        self.sessions.append(self.session)
        self.started = time.perf_counter()

    @staticmethod
    def _read(path: Path) -> dict[str, Any]:
        try:
            data = json.loads(read_input_bytes(path, 64 << 20))
            return data if isinstance(data, dict) and data.get("format") == STUDY_FORMAT else {}
        except (OSError, ValueError):
            return {}

    def record_job(self, job: Job, result: dict[str, Any], written: list[str]) -> None:
        """A finished job: its runs written now, its worker's times and host."""
        self.session["runs_done"] += len(written)
        self.session["jobs_done"] += 1
        self.job_records.append(
            {
                "job": job.index,
                "kind": job.kind,
                "algos": job.algos,
                "runs": [r.name for r in job.runs],
                "written": written,
                "seconds": result["seconds"],
                "train_seconds": max(result["train_seconds"].values(), default=0.0),
                "import_seconds": result.get("import_seconds", 0.0),
                "host": result.get("host"),
                "pid": result.get("pid"),
                "session": len(self.sessions),
            }
        )
        self.save()

    def record_failure(self, count: int) -> None:
        """How many jobs of this session failed so far."""
        self.session["failures"] = count

    def save(self, *, closing: bool = False) -> None:
        """Write ``study.json``; ``closing`` ends the session (and says whether the study is complete)."""
        self.session["wall_seconds"] = time.perf_counter() - self.started
        if closing:
            self.session["finished"] = time.strftime("%Y-%m-%dT%H:%M:%S")
        data = {
            "format": STUDY_FORMAT,
            "name": self.study.name,
            "config": str(self.study.path),
            "config_sha256": self.study.sha256,
            "runs_total": len(self.runs),
            "runs_finished": len(self.finished),
            "complete": closing and len(self.finished) == len(self.runs),
            "stack": self.study.stack,
            "batches": sum(1 for j in self.jobs if j.kind == "dqn"),
            "sb3_jobs": sum(1 for j in self.jobs if j.kind == "sb3"),
            "wall_seconds": sum(s["wall_seconds"] for s in self.sessions),
            "per_algo": time_split(self.job_records),
            "sessions": self.sessions,
            "jobs": self.job_records,
        }
        write_json(self.path, data)


class RunProgress:
    """The driver's progress bar in runs: training episodes fill most of a run, its written
    folder the rest (nothing when ``progress`` is off or nothing is to do)."""

    def __init__(self, study: Study, runs: list[PlannedRun], total: int, finished: set[str], enabled: bool):
        self.finished = finished
        self.episodes_of = {r.name: r.config.episodes for r in runs}
        self.partial: dict[str, float] = {}  # the share of its bar each unfinished run has filled
        self.bar = None
        if enabled and total:
            from tqdm import tqdm

            self.bar = tqdm(
                total=total,
                desc=printable(study.name),
                unit="run",
                dynamic_ncols=True,
                file=sys.stderr,
                bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.1f}/{total_fmt} runs [{elapsed}<{remaining}{postfix}]",
            )

    @property
    def sink(self) -> Callable[[int, dict[str, int]], None] | None:
        """What the backend calls with training progress; None when there is no bar."""
        return self.episodes if self.bar is not None else None

    def episodes(self, _job: int, done: dict[str, int]) -> None:
        """Training episodes done so far by the runs of a job."""
        delta = 0.0
        for name, count in done.items():
            if name in self.finished:
                continue
            fraction = min(TRAINING_SHARE, TRAINING_SHARE * count / max(1, self.episodes_of[name]))
            delta += fraction - self.partial.get(name, 0.0)
            self.partial[name] = fraction
        self._advance(delta)

    def written(self, names: list[str], jobs_done: int, jobs_total: int) -> None:
        """Runs whose folders were just written."""
        if self.bar is not None:
            self._advance(sum(1.0 - self.partial.pop(name, 0.0) for name in names))
            self.bar.set_postfix_str(f"jobs {jobs_done}/{jobs_total}", refresh=True)

    def _advance(self, amount: float) -> None:
        """Move the bar on by ``amount`` runs, never past its total (a resumed job's runs are
        counted from what is left of them, and float sums of shares can overshoot by a hair)."""
        room = self.bar.total - self.bar.n
        if amount > 0 and room > 0:
            self.bar.update(min(amount, room))

    def close(self) -> None:
        """End the bar."""
        if self.bar is not None:
            self.bar.close()


def _check_backend(backend: str, workers: int | None, ray_address: str | None) -> None:
    if backend not in ("local", "ray"):
        raise AgentError(f"unknown backend {backend!r}; use local or ray")
    if workers is not None and (not isinstance(workers, int) or workers < 1):
        raise AgentError(f"--workers must be at least 1, got {workers}")
    if ray_address and backend != "ray":
        raise AgentError("--ray-address needs --backend ray")


def _check_memory(study: Study, jobs: list[Job]) -> None:
    """Refuse settings that cannot fit before any job starts."""
    for job in jobs:
        check_training_memory(
            [r.config for r in job.runs],
            where=f"{study.path}: job {job.index} ({job.runs[0].name} ...)",
            shapes=[r.maze.shape for r in job.runs],
        )


def _plural(count: int, word: str, plural: str) -> str:
    return f"{count} {word if count == 1 else plural}"


def run_study(
    study: Study,
    out_dir: str | os.PathLike,
    *,
    workers: int | None = None,
    backend: str = "local",
    ray_address: str | None = None,
    progress: bool = True,
    log: Callable[[str], None] | None = None,
    only_algos: set[str] | None = None,
) -> StudyOutcome:
    """Run every unfinished run of ``study`` into ``out_dir``; record ``study.json``.

    ``only_algos``: train only the jobs of these algorithms now (an empty set trains nothing,
    for a report of what has finished); the others wait for a later call."""
    _check_backend(backend, workers, ray_address)
    workers = workers or default_workers()
    log = log or (lambda message: print(message, file=sys.stderr))
    out_dir = Path(out_dir)
    make_dirs(out_dir / "runs")  # never through a link (infra.confine)
    runs = expand(study, out_dir)
    jobs = pack(runs, study.stack)
    _check_memory(study, jobs)
    finished = {r.name for r in runs if run_is_finished(r)}
    for name, why in broken_links(runs, finished):  # what a later maze starts from, by content
        finished.discard(name)
        log(printable(f"{out_dir / 'runs' / name}: {why}; that stage is not finished: it trains again"))
    retest_finished(runs, finished, log)  # a test mode added to the config after they finished
    ready, waiting = schedule(jobs, finished)
    if only_algos is not None:
        ready = [job for job in ready if set(job.algos) <= only_algos]
        waiting = {i for i in waiting if set(jobs[i].algos) <= only_algos}
    todo = ready + [job for job in jobs if job.index in waiting]
    pending_runs = sum(1 for job in todo for r in job.runs if r.name not in finished or job.index in waiting)
    by_index = {job.index: job for job in jobs}
    journal = StudyJournal(
        out_dir / "study.json",
        study,
        runs,
        jobs,
        finished,
        backend=backend,
        workers=workers,
        ray_address=ray_address,
    )
    batches, sb3 = sum(1 for j in todo if j.kind == "dqn"), sum(1 for j in todo if j.kind == "sb3")
    log(
        f"{printable(study.name)}: {len(runs)} runs, {len(finished)} already finished; {pending_runs} to do in "
        f"{len(todo)} jobs ({_plural(batches, 'stacked DQN batch', 'stacked DQN batches')} of <= {study.stack}, "
        f"{_plural(sb3, 'SB3 run', 'SB3 runs')}) on {backend} with {_plural(workers, 'worker', 'workers')}"
    )
    failures: list[tuple[int, str]] = []
    bar = RunProgress(study, runs, pending_runs, finished, progress)
    journal.save()

    def payload_for(job, skip=frozenset()) -> dict[str, Any]:
        payload = job_payload(job, skip)
        if backend == "local":  # workers share this disk: a stopped job resumes from its checkpoint
            payload["keep_dir"] = str(out_dir / KEPT_JOBS_DIR / f"job-{job.index}")
        return payload

    def on_result(result: dict[str, Any]) -> list[dict[str, Any]]:
        job = by_index[result["job"]]
        written = []
        for run in job.runs:
            if run.name in result["runs"]:  # the others finished before this session
                write_run_files(run.out_dir, result["runs"][run.name])
                finished.add(run.name)
                written.append(run.name)
        journal.record_job(job, result, written)
        bar.written(written, journal.session["jobs_done"], len(todo))
        if job.then in waiting:  # the chain's next maze starts from what this one wrote
            waiting.discard(job.then)
            return [payload_for(by_index[job.then])]
        return []

    def on_error(index: int, text: str) -> None:
        failures.append((index, text))
        journal.record_failure(len(failures))
        text = text.rstrip()
        names = ", ".join(r.name for r in by_index[index].runs)
        log(f"job {index} ({names}) failed:" + (f"\n{text}" if "\n" in text else f" {text}"))
        kept = out_dir / KEPT_JOBS_DIR / f"job-{index}" / "checkpoint"
        if kept.is_dir():
            log(
                f"job {index}: its checkpoint is kept in {kept.parent}; the same command continues "
                "from it (delete that folder to train the job from its start)"
            )

    payloads = [payload_for(job, finished) for job in ready]
    try:
        if payloads and backend == "local":
            run_local(payloads, workers, on_result, on_error, bar.sink)
        elif payloads:
            run_ray(payloads, workers, ray_address, on_result, on_error, bar.sink)
    finally:
        bar.close()
        journal.save(closing=True)
    session = journal.session
    return StudyOutcome(
        runs,
        jobs,
        session["runs_done"],
        session["runs_skipped"],
        failures,
        session["wall_seconds"],
        journal.path,
    )
