"""A study's DQN job on the local backend keeps its checkpoint in ``DIR/jobs/job-<index>``: a job
stopped mid-training continues from there and ends with the weights of an uninterrupted one."""

from __future__ import annotations

import json
import os
import signal

import pytest
import yaml

from agents.runs import interrupts
from agents.study.config import load_study
from agents.study.packing import pack
from agents.study.plan import expand
from agents.study.worker import KEPT_JOB_FILE, execute_job, job_payload

from conftest import ROOT

ENV01 = ROOT / "saves" / "mazes" / "paper" / "env-01.yaml"


class StopAfterFirstReport:
    """A progress queue that stops the job (SIGTERM to this process, as the driver sends a
    worker) the first time the job reports progress."""

    def __init__(self):
        self.reports = 0

    def put(self, item) -> None:
        self.reports += 1
        if self.reports == 1:
            os.kill(os.getpid(), signal.SIGTERM)


def tiny_study(folder, **fields):
    """A study file of DDQNA on env-01 with a tiny network and short episodes; ``fields`` add
    to or replace its keys."""
    config = folder / "study.yaml"
    study = {
        "format": "ddqna-experiment/1",
        "name": "kept",
        "mazes": [str(ENV01)],
        "algos": ["ddqna"],
        "seeds": 2,
        "test_episodes": 3,
        "settings": {"hidden": 16, "batch_size": 16, "learning_starts": 16, "max_steps": 30},
    }
    config.write_text(yaml.safe_dump({**study, **fields}))
    return config


@pytest.fixture
def payload(tmp_path):
    """The one stacked job (2 runs) of a tiny study, as the driver sends it."""
    (job,) = pack(expand(load_study(tiny_study(tmp_path, episodes=150)), tmp_path / "out"), 8)
    return job_payload(job)


@pytest.mark.slow
def test_a_stopped_job_continues_from_its_kept_checkpoint(payload, tmp_path):
    reference = execute_job(dict(payload, keep_dir=str(tmp_path / "alone")))
    assert not (tmp_path / "alone").exists()  # a finished job leaves no folder behind

    kept = tmp_path / "jobs" / "job-0"
    stopped = dict(payload, keep_dir=str(kept), checkpoint_every=10)
    queue = StopAfterFirstReport()
    with pytest.raises(interrupts.Interrupted):
        execute_job(stopped, queue)
    assert queue.reports == 1 and (kept / "checkpoint" / "checkpoint.pt").is_file()
    assert [name for name, _ in json.loads((kept / KEPT_JOB_FILE).read_text())] == [
        r["name"] for r in payload["runs"]
    ]

    resumed = execute_job(stopped)
    assert not kept.exists()
    for name, files in reference["runs"].items():
        again = resumed["runs"][name]
        assert again["model.pt"] == files["model.pt"], name  # bit for bit the uninterrupted weights
        assert json.loads(again["train.json"])["resumed"] is True
        assert json.loads(again["test.json"])["goal_rate"] == json.loads(files["test.json"])["goal_rate"]


def test_a_job_that_fails_after_training_keeps_its_checkpoint_for_the_re_run(tmp_path, monkeypatch):
    """A job that fails late (here its test, as on a full disk) keeps its kept folder: the
    re-run the failure line asks for continues from the checkpoint instead of training again."""
    import agents.runs.jobs as jobs

    (job,) = pack(expand(load_study(tiny_study(tmp_path, episodes=20)), tmp_path / "out"), 8)
    reference = execute_job(job_payload(job))
    kept = tmp_path / "jobs" / "job-0"
    payload = dict(job_payload(job), keep_dir=str(kept), checkpoint_every=5)

    def full_disk(*_args, **_kwargs):
        raise OSError(28, "No space left on device")

    with monkeypatch.context() as patch:
        patch.setattr(jobs, "test_trained_run", full_disk)
        with pytest.raises(OSError, match="No space left"):
            execute_job(payload)
    assert (kept / "checkpoint" / "checkpoint.pt").is_file()
    resumed = execute_job(payload)
    assert not kept.exists()
    for name, files in reference["runs"].items():
        again = resumed["runs"][name]
        assert json.loads(again["train.json"])["resumed"] is True
        assert again["model.pt"] == files["model.pt"], name


def _first_run_spec(payload, kept):
    """The payload's first run and its ``RunSpec`` writing under the kept folder ``kept``."""
    from agents.learning.config import AgentConfig
    from agents.runs.jobs import RunSpec
    from sim.maze import Maze

    item = payload["runs"][0]
    spec = RunSpec(
        maze=Maze.from_dict(item["maze"]),
        config=AgentConfig.from_dict(item["config"]),
        seed=item["seed"],
        out_dir=kept / item["name"],
        test_episodes=3,
    )
    return item, spec


def test_a_kept_folder_made_for_other_runs_is_emptied_not_resumed(payload, tmp_path):
    from agents.study.worker import _kept_checkpoints

    kept = tmp_path / "job-0"
    (kept / "checkpoint").mkdir(parents=True)
    (kept / "checkpoint" / "checkpoint.pt").write_bytes(b"another job's")
    (kept / KEPT_JOB_FILE).write_text(json.dumps([["other", "0" * 64]]))
    item, spec = _first_run_spec(payload, kept)
    assert _kept_checkpoints(kept, [spec], [item]) == kept / "checkpoint"
    assert not (kept / "checkpoint").exists()
    assert json.loads((kept / KEPT_JOB_FILE).read_text())[0][0] == item["name"]
    (kept / "checkpoint").mkdir()
    (kept / "checkpoint" / "checkpoint.pt").write_bytes(b"this job's")
    _kept_checkpoints(kept, [spec], [item])  # made for these runs: kept as it is
    assert (kept / "checkpoint" / "checkpoint.pt").read_bytes() == b"this job's"


def test_a_kept_folder_made_for_another_start_of_the_same_runs_is_emptied(payload, tmp_path):
    """Two sequential stages of one maze and seed have the same settings; only the carried run
    they start from tells them apart, so its bytes are part of the kept folder's identity."""
    from agents.study.worker import _kept_checkpoints

    kept = tmp_path / "job-0"
    item, spec = _first_run_spec(payload, kept)
    first = [dict(item, start={"from": "env-01", "name": "carry.pt", "bytes": b"stage one"})]
    _kept_checkpoints(kept, [spec], first)
    (kept / "checkpoint").mkdir()
    (kept / "checkpoint" / "checkpoint.pt").write_bytes(b"from stage one")
    _kept_checkpoints(kept, [spec], first)
    assert (kept / "checkpoint" / "checkpoint.pt").read_bytes() == b"from stage one"
    other = [dict(item, start={"from": "env-01", "name": "carry.pt", "bytes": b"another carry"})]
    _kept_checkpoints(kept, [spec], other)
    assert not (kept / "checkpoint").exists()


def test_a_sequential_stage_with_carried_memories_of_different_sizes_keeps_checkpoints(tmp_path, monkeypatch):
    """The second maze of a sequential study starts each seed from its own replay memory, of its
    own size, and its own Adam step count: the kept job's checkpoints hold each ring and count
    (a checkpoint of one shared ring failed the job at its first one)."""
    import agents.study.worker as worker
    from agents.study.runner import run_study

    monkeypatch.setattr(worker, "JOB_CHECKPOINT_EVERY", 2)
    config = tiny_study(
        tmp_path,
        name="chain",
        protocol="sequential",
        mazes=[str(ENV01), str(ROOT / "saves" / "mazes" / "paper" / "env-02.yaml")],
        episodes=12,
        test_episodes=2,
    )
    outcome = run_study(load_study(config), tmp_path / "out", workers=1, progress=False, log=lambda _: None)
    assert outcome.failures == [] and outcome.done == 4
    assert not any((tmp_path / "out" / "jobs").glob("job-*"))
