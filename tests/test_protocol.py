"""The study's ``protocol: sequential`` and ``train --init-from``: the paper's Section 4.1."""

from __future__ import annotations

import textwrap

import pytest
import yaml
from inprocess import run_main

from agents.errors import AgentError
from agents.study.config import load_study
from agents.study.packing import pack
from agents.study.plan import expand
from agents.study.resume import schedule
from agents.study.runner import run_study

from conftest import ROOT

PAPER = ROOT / "saves" / "mazes" / "paper"


def _study(tmp_path, protocol="sequential", algos="[ddqna, ppo]", extra=""):
    path = tmp_path / "seq.yaml"
    path.write_text(
        textwrap.dedent(
            f"""\
            format: ddqna-experiment/1
            name: seq
            mazes:
              - {PAPER / "env-01.yaml"}
              - {PAPER / "env-02.yaml"}
              - {PAPER / "env-03.yaml"}
            algos: {algos}
            seeds: 2
            episodes: 4
            test_episodes: 2
            protocol: {protocol}
            settings: {{max_steps: 40, hidden: 8, batch_size: 8, learning_starts: 8}}
            """
        )
        + extra
    )
    return path


def test_protocol_is_checked(tmp_path):
    with pytest.raises(AgentError, match="protocol: must be one of independent, sequential"):
        load_study(_study(tmp_path, protocol="shuffled"))
    independent = expand(load_study(_study(tmp_path, protocol="independent")), tmp_path)
    assert all(run.started_from is None for run in independent)


def test_sequential_runs_chain_through_the_mazes_in_file_order(tmp_path):
    runs = expand(load_study(_study(tmp_path, algos="[ddqna]")), tmp_path)
    by_name = {r.name: r for r in runs}
    assert by_name["env-01__ddqna__s0"].started_from is None
    assert by_name["env-02__ddqna__s0"].started_from == "env-01__ddqna__s0"
    assert by_name["env-03__ddqna__s1"].started_from == "env-02__ddqna__s1"
    jobs = pack(runs, stack=8)
    # one job per maze, the seeds stacked, each after the one before
    assert [[r.name for r in job.runs] for job in jobs] == [
        [f"env-0{m}__ddqna__s0", f"env-0{m}__ddqna__s1"] for m in (1, 2, 3)
    ]
    assert [(job.after, job.then) for job in jobs] == [(None, 1), (0, 2), (1, None)]
    # a chain resumes at its first unfinished stage, and every later stage is trained again after it
    ready, waiting = schedule(jobs, {"env-01__ddqna__s0", "env-01__ddqna__s1", "env-03__ddqna__s0"})
    assert [job.index for job in ready] == [1] and waiting == {2}
    ready, waiting = schedule(jobs, {r.name for r in runs})
    assert ready == [] and waiting == set()


def test_ppo_chains_are_one_seed_a_job(tmp_path):
    jobs = pack(expand(load_study(_study(tmp_path, algos="[ppo]")), tmp_path), stack=8)
    assert len(jobs) == 6 and all(job.chain and len(job.runs) == 1 for job in jobs)
    assert sorted(job.runs[0].seed for job in jobs if job.after is None) == [0, 1]


def test_a_sequential_study_hands_each_maze_on_and_resumes_bit_for_bit(tmp_path):
    study = load_study(_study(tmp_path))
    out = tmp_path / "out"
    outcome = run_study(study, out, workers=1, progress=False, log=lambda _m: None)
    assert not outcome.failures
    runs = out / "runs"
    for algo in ("ddqna", "ppo"):
        meta = yaml.safe_load((runs / f"env-03__{algo}__s1" / "run.yaml").read_text())
        assert meta["started_from"] == f"env-02__{algo}__s1"
        assert (runs / f"env-02__{algo}__s1" / "carry.pt").is_file()
        assert not (runs / f"env-03__{algo}__s1" / "carry.pt").exists()  # the last maze hands on to no one
    reference = (runs / "env-03__ddqna__s0" / "model.pt").read_bytes()
    for name in ("env-03__ddqna__s0", "env-03__ddqna__s1"):
        for file in (runs / name).rglob("*"):
            if file.is_file():
                file.unlink()
    again = run_study(study, out, workers=1, progress=False, log=lambda _m: None)
    assert again.done == 2 and again.skipped == 10
    assert (runs / "env-03__ddqna__s0" / "model.pt").read_bytes() == reference


def test_train_init_from_starts_from_a_run_and_records_it(tmp_path):
    first, second = tmp_path / "first", tmp_path / "second"
    common = ["--episodes", "3", "--test-episodes", "1", "--eval-every", "0", "--quiet"]
    small = ["--set", "hidden=8", "--set", "max_steps=30", "--set", "learning_starts=8"]
    assert run_main("train", str(PAPER / "env-01.yaml"), "--out", str(first), *common, *small).returncode == 0
    assert not (first / "carry.pt").exists()
    result = run_main(
        "train", str(PAPER / "env-02.yaml"), "--out", str(second), "--init-from", str(first), *common, *small
    )
    assert result.returncode == 0, result.stderr
    meta = yaml.safe_load((second / "run.yaml").read_text())
    assert meta["started_from"] == str(first)
    assert (second / "carry.pt").is_file()  # it hands on in turn
    wrong = run_main(
        "train",
        str(PAPER / "env-02.yaml"),
        "--algo",
        "ddqn",
        "--out",
        str(tmp_path / "x"),
        "--init-from",
        str(first),
        *common,
        *small,
    )
    assert wrong.returncode == 2 and "is a ddqna run; this run trains ddqn" in wrong.stderr
    misfit = run_main(
        "train",
        str(PAPER / "env-02.yaml"),
        "--out",
        str(tmp_path / "y"),
        "--init-from",
        str(first),
        *common,
        "--set",
        "hidden=16",
    )
    assert misfit.returncode == 2 and "does not fit" in misfit.stderr


def test_the_protocol_comparison_tests_the_difference(tmp_path):
    from agents.study.protocols import comparison

    header = "run,maze,cell,seed,test_episodes,test_goal_rate\n"
    for name, rates in (("seq", [1.0, 0.9, 1.0]), ("ind", [0.0, 0.1, 0.0])):
        folder = tmp_path / name
        folder.mkdir()
        lines = [
            f"{maze}__ddqna__s{seed},{maze},ddqna,{seed},100,{rate}"
            for maze in ("env-01", "env-02")
            for seed, rate in enumerate(rates)
        ]
        (folder / "results.csv").write_text(header + "\n".join(lines) + "\n")
    text = comparison(tmp_path / "seq", tmp_path / "ind")
    assert "| DDQNA | 96.7 ± 5.8 (n=3) | 3.3 ± 5.8 (n=3) | 93.3 |" in text
    assert "| DDQNA | env-01 | 96.7 ± 5.8 (n=3) | 3.3 ± 5.8 (n=3) | **< 0.001** | **< 0.001** |" in text
