"""Nothing stale: a study run is finished only for the same maze content and settings, a
resume refuses a checkpoint that no longer fits (edited run.yaml, replay out of range, no
dropout generators), ``test`` writes its two files as a pair, ``train.json`` counts every
part of a resumed run, and every refusal names a way out (``--restart``, the lock's holder).
"""

from __future__ import annotations

import json
import shutil
import types
from pathlib import Path

import pytest
import torch
import yaml
from inprocess import run_main
from test_cli_agents import ENV01, SMALL
from test_faults_disk import fill_up

import agents.runs.hooks as hooks
import agents.runs.interrupts as interrupts
from agents.errors import AgentError
from agents.learning.checkpoint import load_checkpoint, save_checkpoint, trainer_state
from agents.learning.config import AgentConfig
from agents.learning.trainer import Trainer
from agents.runs.jobs import RunSpec, write_run_header
from agents.runs.lock import FolderLock
from agents.study.config import load_study
from agents.study.plan import expand
from agents.study.resume import run_is_finished
from sim.maze import Maze

TRAIN = [
    "--algo",
    "ddqna",
    "--seed",
    "1",
    "--quiet",
    "--checkpoint-every",
    "5",
    *SMALL,
    "--set",
    "max_steps=50",
]


def lines(text: str) -> list[str]:
    return [line for line in text.splitlines() if line.strip()]


def assert_refused(proc, *fragments: str) -> None:
    assert proc.returncode == 2, proc.stdout + proc.stderr
    shown = lines(proc.stderr)
    assert len(shown) == 1 and all(f in shown[0] for f in fragments), proc.stderr


# ---------------------------------------------------------------------------- studies


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    """(config path, maze path, out) of a finished one-run study on a copy of env-01."""
    folder = tmp_path_factory.mktemp("study")
    maze = folder / "env-01.yaml"
    shutil.copy(ENV01, maze)
    config = folder / "study.yaml"
    config.write_text(
        yaml.safe_dump(
            {
                "format": "ddqna-experiment/1",
                "name": "stale",
                "mazes": [str(maze)],
                "algos": ["ddqna"],
                "seeds": 1,
                "episodes": 3,
                "test_episodes": 2,
                "settings": {"hidden": 16, "batch_size": 16, "learning_starts": 16, "max_steps": 30},
            }
        )
    )
    out = folder / "out"
    proc = run_main("--no-display", "experiment", str(config), "--out", str(out), "--workers", "1", "--quiet")
    assert proc.returncode == 0, proc.stderr
    return config, maze, out


def test_a_finished_study_run_records_its_fingerprint_and_counts_as_finished(study):
    config, _, out = study
    (run,) = expand(load_study(config), out)
    assert run_is_finished(run)
    meta = yaml.safe_load((run.out_dir / "run.yaml").read_text())
    assert len(meta["fingerprint"]) == 64


def test_a_run_recorded_before_a_later_setting_existed_still_counts_as_finished(study, tmp_path):
    """A setting added since (``LATER_SETTINGS``) is absent from older ``run.yaml`` files: at its
    earlier value it is no part of the run's identity, so the study resumes instead of training
    every run again; set to anything else it is a different run."""
    from agents.learning.config import LATER_SETTINGS

    config, _, out = study
    copy = tmp_path / "out"
    shutil.copytree(out, copy)
    (run,) = expand(load_study(config), copy)
    meta = yaml.safe_load((run.out_dir / "run.yaml").read_text())
    assert set(LATER_SETTINGS) <= set(meta["config"])
    older = dict(meta, config={k: v for k, v in meta["config"].items() if k not in LATER_SETTINGS})
    (run.out_dir / "run.yaml").write_text(yaml.safe_dump(older))
    assert run_is_finished(run)
    changed = dict(meta, config=dict(meta["config"], obstacle_reach=True))
    (run.out_dir / "run.yaml").write_text(yaml.safe_dump(changed))
    assert not run_is_finished(run)


def test_an_edited_maze_under_the_same_name_is_not_finished(study, tmp_path):
    """F15: after the grid changed, the re-run said "1 already finished" and reported the old run."""
    config, maze_path, out = study
    edited = tmp_path / "env-01.yaml"
    data = yaml.safe_load(maze_path.read_text())
    row = data["grid"][0]
    free = next(i for i, c in enumerate(row) if c == "." and i > 0)
    data["grid"][0] = row[:free] + "#" + row[free + 1 :]
    edited.write_text(yaml.safe_dump(data))
    assert Maze.load(edited).name == Maze.load(maze_path).name
    other = tmp_path / "study.yaml"
    other.write_text(config.read_text().replace(str(maze_path), str(edited)))
    (run,) = expand(load_study(other), out)
    assert not run_is_finished(run)


@pytest.mark.parametrize(
    "text",
    [
        "seed: !!int\n",
        "seed: !!bool maybe\n",
        "created: !!timestamp x\n",
        "config: " + "[" * 5000 + "]" * 5000,
    ],
)
def test_a_hostile_run_yaml_makes_the_run_unfinished_not_a_traceback(study, tmp_path, text):
    """F4: IndexError, KeyError, AttributeError or RecursionError from run_is_finished."""
    config, _, out = study
    copy = tmp_path / "out"
    shutil.copytree(out, copy)
    (run,) = expand(load_study(config), copy)
    (run.out_dir / "run.yaml").write_text("format: ddqna-run/1\n" + text)
    assert run_is_finished(run) is False


# ---------------------------------------------------------------------------- resume


def interrupt_after(monkeypatch, steps: int) -> None:
    """The next train is stopped as by Ctrl+C after ``steps`` trainer steps."""
    calls = [0]

    def requested() -> bool:
        calls[0] += 1
        return calls[0] > steps

    monkeypatch.setattr(interrupts, "requested", requested)


@pytest.fixture
def stopped(tmp_path, monkeypatch):
    """A 30-episode run stopped mid-training, its first part timed by a clock that runs 1000x."""
    clock = [0.0]

    def fast() -> float:
        clock[0] += 1000.0
        return clock[0]

    monkeypatch.setattr(hooks, "time", types.SimpleNamespace(perf_counter=fast))
    interrupt_after(monkeypatch, 300)
    out = tmp_path / "run"
    proc = run_main("train", ENV01, "--out", str(out), "--episodes", "30", "--test-episodes", "3", *TRAIN)
    assert proc.returncode == 130 and "checkpoint saved" in proc.stderr, proc.stderr
    monkeypatch.undo()
    return out


def checkpoint_meta(out: Path) -> dict:
    return json.loads(torch.load(out / "checkpoint" / "checkpoint.pt", weights_only=True)["meta"])


def test_train_json_counts_every_part_of_a_resumed_run_and_created_is_kept(stopped):
    """F9: wall_seconds counted only the last part; run.yaml's created was rewritten."""
    first = checkpoint_meta(stopped)["wall_seconds"][0]
    assert first >= 1000.0
    meta = yaml.safe_load((stopped / "run.yaml").read_text())
    meta["created"] = "2001-02-03T04:05:06"
    (stopped / "run.yaml").write_text(yaml.safe_dump(meta, sort_keys=False))
    proc = run_main("train", "--resume", str(stopped), "--quiet")
    assert proc.returncode == 0, proc.stderr
    train = json.loads((stopped / "train.json").read_text())
    assert train["wall_seconds"] > first
    assert train["steps_per_second"] == pytest.approx(train["env_steps"] / train["wall_seconds"])
    assert yaml.safe_load((stopped / "run.yaml").read_text())["created"] == "2001-02-03T04:05:06"


@pytest.mark.parametrize("edit", ["one maze cell", "max_steps"])
def test_a_resume_on_an_edited_run_yaml_is_refused(stopped, edit):
    """F8: a one-cell edit of run.yaml's maze, or another max_steps, was resumed without a word."""
    meta = yaml.safe_load((stopped / "run.yaml").read_text())
    if edit == "max_steps":
        meta["config"]["max_steps"] = 60
    else:
        row = meta["maze"]["grid"][0]
        free = next(i for i, c in enumerate(row) if c == "." and i > 0)
        meta["maze"]["grid"][0] = row[:free] + "#" + row[free + 1 :]
    (stopped / "run.yaml").write_text(yaml.safe_dump(meta, sort_keys=False))
    assert_refused(run_main("train", "--resume", str(stopped), "--quiet"), "edited", "--restart")
    proc = run_main("train", "--resume", str(stopped), "--restart", "--quiet", "--test-episodes", "0")
    assert proc.returncode == 0, proc.stderr  # the way out: train it again, as run.yaml says now
    assert json.loads((stopped / "train.json").read_text())["episodes"] == 30


@pytest.fixture(scope="module")
def checkpointed(tmp_path_factory):
    """(maze, config, folder): a checkpoint of a 20-episode run after episode 10."""
    maze = Maze.load(ENV01)
    config = AgentConfig.for_algo("ddqna", episodes=20, hidden=16, batch_size=16, learning_starts=16)
    trainer = Trainer.single(maze, config, 1)
    while trainer.runs[0].episode < 10:
        trainer.step()
    folder = tmp_path_factory.mktemp("ckpt")
    save_checkpoint(trainer, folder)
    return maze, config, folder


def _replay(change):
    def edit(data, meta):
        change(data["replay"])

    return edit


DAMAGE = {
    "no dropout generators (F7)": (lambda d, m: m.update(dropout_rngs=[]), "dropout_rngs"),
    "replay position past the end (F3)": (_replay(lambda r: r.update(position=10**6)), "replay position"),
    "replay size past the capacity": (_replay(lambda r: r.update(size=10**9)), "replay size"),
    "replay action 99 (F3)": (_replay(lambda r: r["actions"].__setitem__((0, 0), 99)), "replay actions"),
    "replay actions as floats": (_replay(lambda r: r.update(actions=r["actions"].float())), "integers"),
    "replay obs cut short": (_replay(lambda r: r.update(obs=r["obs"][:, :3])), "replay obs"),
    "terminated 7": (_replay(lambda r: r["terminated"].__setitem__((0, 0), 7.0)), "only 0 and 1"),
    "wall_seconds negative": (lambda d, m: m.update(wall_seconds=[-1.0]), "wall_seconds"),
}


@pytest.mark.parametrize("name", list(DAMAGE))
def test_a_checkpoint_out_of_range_is_refused_before_use(checkpointed, tmp_path, name):
    maze, config, folder = checkpointed
    damage, fragment = DAMAGE[name]
    data = torch.load(folder / "checkpoint.pt", weights_only=True)
    meta = json.loads(data["meta"])
    damage(data, meta)
    data["meta"] = json.dumps(meta)
    torch.save(data, tmp_path / "checkpoint.pt")
    trainer = Trainer.single(maze, config, 1)
    before = trainer_state(trainer)["meta"]
    with pytest.raises(AgentError, match=fragment):
        load_checkpoint(trainer, tmp_path)
    assert trainer_state(trainer)["meta"] == before


def test_an_intact_checkpoint_of_the_new_format_loads(checkpointed):
    maze, config, folder = checkpointed
    trainer = Trainer.single(maze, config, 1)
    assert load_checkpoint(trainer, folder) == [0.0] and trainer.runs[0].episode == 10


# ---------------------------------------------------------------------------- test and its files


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    out = tmp_path_factory.mktemp("trained") / "run"
    proc = run_main("train", ENV01, "--out", str(out), "--episodes", "4", "--test-episodes", "10", *TRAIN)
    assert proc.returncode == 0, proc.stderr
    return out


def test_test_writes_its_two_files_as_a_pair_or_neither(trained, tmp_path, monkeypatch):
    """F5: on a full disk, the old 10-episode test.json stayed beside a new test_episodes.json."""
    run = tmp_path / "run"
    shutil.copytree(trained, run)
    old = {name: (run / name).read_bytes() for name in ("test.json", "test_episodes.json")}
    fill_up(monkeypatch, "test.json")
    assert_refused(run_main("test", str(run), "--episodes", "12"), "test.json", "No space left on device")
    assert {name: (run / name).read_bytes() for name in old} == old
    assert not [p for p in run.rglob(".*") if ".tmp" in p.name]
    monkeypatch.undo()
    assert run_main("test", str(run), "--episodes", "12").returncode == 0
    assert json.loads((run / "test.json").read_text())["episodes"] == 12
    assert len(json.loads((run / "test_episodes.json").read_text())["episodes"]) == 12


def test_test_on_a_run_still_training_names_the_lock(trained, tmp_path):
    run = tmp_path / "run"
    shutil.copytree(trained, run)
    (run / "model.pt").unlink()  # as a run in its first part has none yet
    with FolderLock(run):
        assert_refused(run_main("test", str(run)), "in use by process", "wait for it to finish")
    assert "model.pt: missing" in run_main("test", str(run)).stderr  # unlocked: the file is missing


# ---------------------------------------------------------------------------- a way out


def test_a_baseline_run_that_cannot_resume_points_to_restart_and_restart_trains_it(tmp_path):
    """An interrupted PPO run was told to --resume, which refused PPO, and the same command
    was refused too: the only way out was deleting the folder."""
    maze = Maze.load(ENV01)
    for algo in ("ppo", "a2c"):
        out = tmp_path / algo
        config = AgentConfig.for_algo(algo, episodes=3, max_steps=20)
        write_run_header(RunSpec(maze=maze, config=config, seed=0, out_dir=out, test_episodes=2))
        assert_refused(run_main("train", "--resume", str(out)), "--restart")
        assert_refused(run_main("train", ENV01, "--out", str(out), "--algo", algo), "--restart")
    out = tmp_path / "a2c"
    proc = run_main("train", "--resume", str(out), "--restart", "--quiet", "--test-episodes", "2")
    assert proc.returncode == 0, proc.stderr
    assert json.loads((out / "test.json").read_text())["algo"] == "a2c"
    assert_refused(run_main("train", ENV01, "--restart", "--out", str(tmp_path / "x")), "--resume")


def test_a_family_too_large_to_build_is_refused_up_front():
    """F14: ``--mazes random:64x64:count=100000`` printed nothing for over 5 minutes."""
    proc = run_main("train", "--mazes", "random:64x64:count=100000", "--quiet")
    assert_refused(proc, "cells", "count=244")


def test_a_resumed_run_is_tested_as_the_command_that_started_it_asked(tmp_path, monkeypatch):
    """``--resume`` tested 100 episodes where ``--test-episodes 3`` was asked, and evaluated
    every 50 episodes after evaluations every 10: the resumed run was not the run asked for."""
    out = tmp_path / "run"
    asked = ["--test-episodes", "3", "--eval-every", "10", "--eval-episodes", "2"]
    interrupt_after(monkeypatch, 300)
    proc = run_main("train", ENV01, "--out", str(out), "--episodes", "30", *asked, *TRAIN)
    assert proc.returncode == 130 and "checkpoint saved" in proc.stderr, proc.stderr
    monkeypatch.undo()
    proc = run_main("train", "--resume", str(out), "--quiet")
    assert proc.returncode == 0, proc.stderr
    assert json.loads((out / "test.json").read_text())["episodes"] == 3
    rows = (out / "eval.csv").read_text().splitlines()[1:]
    assert [row.split(",")[:2] for row in rows] == [["10", "2"], ["20", "2"], ["30", "2"]]
    meta = yaml.safe_load((out / "run.yaml").read_text())
    assert meta["testing"] == {"test_episodes": 3, "eval_every": 10, "eval_episodes": 2}
    interrupt_after(monkeypatch, 100)
    proc = run_main("train", "--resume", str(out), "--restart", "--quiet", "--test-episodes", "4")
    assert proc.returncode == 130, proc.stderr  # a flag given again wins, and is kept if stopped again
    monkeypatch.undo()
    assert yaml.safe_load((out / "run.yaml").read_text())["testing"]["test_episodes"] == 4
    assert run_main("train", "--resume", str(out), "--quiet").returncode == 0
    assert json.loads((out / "test.json").read_text())["episodes"] == 4


def test_a_run_yaml_whose_testing_is_not_numbers_is_refused(stopped):
    meta = yaml.safe_load((stopped / "run.yaml").read_text())
    meta["testing"] = {"test_episodes": "all"}
    (stopped / "run.yaml").write_text(yaml.safe_dump(meta, sort_keys=False))
    assert_refused(run_main("train", "--resume", str(stopped), "--quiet"), "testing", "whole numbers")


class _Payload:
    """Pickles as a call of ``os.system``: what a hostile "weights" file holds."""

    def __reduce__(self):
        import os

        return (os.system, ("true",))


def _loaders():
    from agents.baselines.sb3 import load_sb3_carry
    from agents.learning.carry import read_carry_file
    from agents.runs.folder import load_weights

    return {
        "model.pt": lambda folder: load_weights(folder / "model.pt"),
        "checkpoint.pt": lambda folder: load_checkpoint(
            Trainer.single(Maze.load(ENV01), AgentConfig(), 0), folder
        ),
        "carry.pt": lambda folder: read_carry_file(folder / "carry.pt"),
        "carry.pt of a PPO run": lambda folder: load_sb3_carry(folder),
    }


@pytest.mark.parametrize("name", list(_loaders()))
def test_a_file_of_python_objects_is_refused_without_torchs_warnings(tmp_path, name):
    """torch warned "Detected pickle protocol 4 ..." on stderr, lines ahead of the refusal."""
    import pickle
    import warnings

    target = tmp_path / ("carry.pt" if name.startswith("carry") else name)
    target.write_bytes(pickle.dumps({"x": _Payload()}, protocol=4))
    with warnings.catch_warnings(record=True) as warned:
        warnings.simplefilter("always")
        with pytest.raises(AgentError) as caught:
            _loaders()[name](tmp_path)
    assert len(str(caught.value).splitlines()) == 1, str(caught.value)
    assert not [str(w.message) for w in warned], [str(w.message) for w in warned]


@pytest.mark.parametrize(
    "given, flag",
    [
        (["--set", "episodes=5"], "--set"),
        (["--episodes", "5"], "--episodes"),
        (["--seed", "0"], "--seed"),
        (["--algo", "ddqn"], "--algo"),
        ([str(ENV01)], "MAZE"),
    ],
)
def test_a_setting_given_with_resume_is_refused_not_ignored(tmp_path, given, flag):
    """``train --resume DIR --set episodes=5`` trained the episodes of run.yaml without a word."""
    out = tmp_path / "run"
    config = AgentConfig.for_algo(
        "ddqna", episodes=3, max_steps=20, hidden=16, batch_size=16, learning_starts=16
    )
    write_run_header(RunSpec(maze=Maze.load(ENV01), config=config, seed=0, out_dir=out, test_episodes=0))
    proc = run_main("train", "--resume", str(out), "--quiet", "--test-episodes", "0", *given)
    assert_refused(proc, flag, "run.yaml", "--restart")
    assert not (out / "train.json").exists()
