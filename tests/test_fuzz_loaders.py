"""Fuzzed loaders: random bytes, random YAML, mutated valid files and hand-made nasties.

``Maze.from_text`` / ``Maze.load``, ``read_run_yaml`` / ``load_run``, ``load_checkpoint``
and the study loader ``load_study`` each load what they are given or raise ``MazeError`` /
``AgentError`` with a one-line message, never hang (``tests/fuzzing.py``).
"""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import Callable

import pytest
import torch
import yaml
from fuzzing import (
    BOMB,
    FUZZ,
    FUZZ_SLOWER,
    MAZE_BYTES,
    MAZE_DOCS,
    NASTY_MAZES,
    SELF,
    STUDY_BYTES,
    YAML_VALUES,
    change_values,
    dump,
    loads_or_refuses,
    mutate,
    mutation_ops,
)
from hypothesis import given
from hypothesis import strategies as st

from agents.errors import AgentError
from agents.learning.checkpoint import load_checkpoint
from agents.learning.trainer import Trainer
from agents.runs.folder import load_run, read_run_yaml
from agents.study.config import load_study
from sim.maze import Maze, MazeError

from conftest import ROOT

# ---------------------------------------------------------------------------- fixtures


@pytest.fixture(scope="module")
def work(tmp_path_factory) -> Path:
    """A scratch folder for the files the fuzzers write."""
    return tmp_path_factory.mktemp("fuzz")


@pytest.fixture(scope="module")
def run_copy(trained_run, work) -> Callable[[], Path]:
    """``run_copy()``: a fresh copy of the trained run folder (its real model.pt included)."""

    def copy() -> Path:
        target = work / "run"
        shutil.rmtree(target, ignore_errors=True)
        shutil.copytree(trained_run, target)
        return target

    return copy


def _check_maze_bytes(path: Path, data: bytes) -> None:
    path.write_bytes(data)
    maze = loads_or_refuses(lambda: Maze.load(path), MazeError)
    if maze is not None:  # whatever loads saves and loads back the same
        assert Maze.from_text(maze.to_text(), default_name=maze.name) == maze


def _check_run(folder: Path) -> None:
    """``load_run`` (and building the run's policy) loads or raises AgentError; read_run_yaml agrees."""

    def load():
        run = load_run(folder)
        run.policy(run.maze)
        return run

    run = loads_or_refuses(load, AgentError)
    if run is not None:
        assert read_run_yaml(folder)[2] == run.seed
    else:
        loads_or_refuses(lambda: read_run_yaml(folder), AgentError)


# ---------------------------------------------------------------------------- maze loader


@FUZZ
@given(data=st.binary(max_size=4096))
def test_maze_load_random_bytes(work, data):
    _check_maze_bytes(work / "bytes.yaml", data)


@FUZZ
@given(text=st.text(max_size=2000))
def test_maze_from_text_random_text(text):
    loads_or_refuses(lambda: Maze.from_text(text), MazeError)


@FUZZ
@given(doc=YAML_VALUES)
def test_maze_from_text_random_yaml(doc):
    loads_or_refuses(lambda: Maze.from_text(dump(doc)), MazeError)


@FUZZ
@given(doc=MAZE_DOCS)
def test_maze_from_text_maze_shaped_yaml(doc):
    maze = loads_or_refuses(lambda: Maze.from_text(dump(doc)), MazeError)
    if maze is not None:
        assert Maze.from_text(maze.to_text(), default_name=maze.name) == maze


@FUZZ
@given(index=st.integers(0, len(MAZE_BYTES) - 1), ops=mutation_ops())
def test_maze_load_mutated_paper_files(work, index, ops):
    _check_maze_bytes(work / "mutated.yaml", mutate(MAZE_BYTES[index], ops))


@FUZZ
@given(index=st.integers(0, len(MAZE_BYTES) - 1), data=st.data())
def test_maze_from_text_changed_values(index, data):
    doc = change_values(data, yaml.safe_load(MAZE_BYTES[index]))
    loads_or_refuses(lambda: Maze.from_text(dump(doc)), MazeError)


# ---------------------------------------------------------------------------- run loader


@FUZZ
@given(ops=mutation_ops())
def test_load_run_mutated_run_yaml(run_copy, ops):
    folder = run_copy()
    (folder / "run.yaml").write_bytes(mutate((folder / "run.yaml").read_bytes(), ops))
    _check_run(folder)


@FUZZ
@given(data=st.data())
def test_load_run_changed_values(run_copy, data):
    folder = run_copy()
    doc = change_values(data, yaml.safe_load((folder / "run.yaml").read_text()))
    (folder / "run.yaml").write_text(dump(doc), encoding="utf-8")
    _check_run(folder)


@FUZZ
@given(doc=YAML_VALUES | st.binary(max_size=2048))
def test_load_run_random_run_yaml(run_copy, doc):
    folder = run_copy()
    (folder / "run.yaml").write_bytes(doc if isinstance(doc, bytes) else dump(doc).encode())
    _check_run(folder)


@FUZZ_SLOWER
@given(ops=mutation_ops(6))
def test_load_run_mutated_model_pt(run_copy, ops):
    folder = run_copy()
    (folder / "model.pt").write_bytes(mutate((folder / "model.pt").read_bytes(), ops))
    _check_run(folder)


@FUZZ_SLOWER
@given(data=st.data())
def test_load_run_model_pt_with_odd_tensors(run_copy, data):
    """Valid tensor files with the wrong contents: missing, extra, reshaped or non-float tensors."""
    folder = run_copy()
    weights = torch.load(folder / "model.pt", weights_only=True)
    for _ in range(data.draw(st.integers(1, 3))):
        key = data.draw(st.sampled_from(sorted(weights) + ["layers.4.weight", "extra"]))
        action = data.draw(st.sampled_from(["delete", "reshape", "dtype", "scalar"]))
        if action == "delete":
            weights.pop(key, None)
        elif action == "reshape":
            shape = data.draw(st.lists(st.integers(0, 20), min_size=0, max_size=3))
            weights[key] = torch.zeros(shape)
        elif action == "dtype":
            weights[key] = weights.get(key, torch.zeros(2, 2)).to(
                data.draw(st.sampled_from([torch.int64, torch.bool, torch.float16, torch.complex64]))
            )
        else:
            weights[key] = torch.tensor(data.draw(st.floats(allow_nan=True)))
    torch.save(weights, folder / "model.pt")
    _check_run(folder)


@FUZZ_SLOWER
@given(ops=mutation_ops(6))
def test_load_checkpoint_mutated(run_copy, ops):
    """``train --resume``'s loader: a damaged checkpoint.pt loads or raises AgentError."""
    folder = run_copy()
    ckpt = folder / "checkpoint" / "checkpoint.pt"
    ckpt.write_bytes(mutate(ckpt.read_bytes(), ops))
    config, maze, seed = read_run_yaml(folder)
    trainer = Trainer([maze], [config], [seed])
    loads_or_refuses(lambda: load_checkpoint(trainer, folder / "checkpoint"), AgentError)


@FUZZ_SLOWER
@given(ops=mutation_ops(6), doc=st.none() | YAML_VALUES)
def test_read_test_episodes_mutated(run_copy, ops, doc):
    """``test_episodes.json`` (the replay scene, ``screenshot --run``): its records or ValueError."""
    import json

    from agents.runs.evaluate import read_test_episodes

    folder = run_copy()
    path = folder / "test_episodes.json"
    if doc is None:
        path.write_bytes(mutate(path.read_bytes(), ops))
    else:
        data = json.loads(path.read_text())
        data["episodes"][0] = doc
        path.write_text(json.dumps(data, default=str))
    episodes = loads_or_refuses(lambda: read_test_episodes(folder), ValueError)
    for episode in episodes or []:  # what the callers do with a record
        [tuple(cell) for cell in episode.get("path") or []]


# ---------------------------------------------------------------------------- study loader


@FUZZ
@given(index=st.integers(0, len(STUDY_BYTES) - 1), ops=mutation_ops())
def test_load_study_mutated(work, index, ops):
    path = work / "study.yaml"
    path.write_bytes(mutate(STUDY_BYTES[index], ops))
    loads_or_refuses(lambda: load_study(path), AgentError)


@FUZZ
@given(index=st.integers(0, len(STUDY_BYTES) - 1), data=st.data())
def test_load_study_changed_values(work, index, data):
    path = work / "study.yaml"
    path.write_text(dump(change_values(data, yaml.safe_load(STUDY_BYTES[index]))), encoding="utf-8")
    loads_or_refuses(lambda: load_study(path), AgentError)


@FUZZ
@given(doc=YAML_VALUES | st.binary(max_size=2048))
def test_load_study_random(work, doc):
    path = work / "study.yaml"
    path.write_bytes(doc if isinstance(doc, bytes) else dump(doc).encode())
    loads_or_refuses(lambda: load_study(path), AgentError)


# ---------------------------------------------------------------------------- hand-made nasties


@pytest.mark.parametrize("name", sorted(NASTY_MAZES))
def test_nasty_maze_documents(name):
    assert loads_or_refuses(lambda: Maze.from_text(NASTY_MAZES[name]), MazeError) is None


@pytest.mark.parametrize(
    "old,new",
    [
        ("format: ddqna-run/1", f"format: {BOMB}"),
        ("  hidden: 16", f"  hidden: {BOMB}"),
        ("  algo: ddqna", f"  algo: {BOMB}"),
        ("format: ddqna-run/1", f"format: {SELF}"),
        ("seed: 1\n", "seed: " + "9" * 5000 + "\n"),
        ("seed: 1\n", "seed: -1\n"),
        ("  name: env-01", f"  name: {BOMB}"),
    ],
)
def test_nasty_run_yaml(run_copy, old, new):
    folder = run_copy()
    text = (folder / "run.yaml").read_text()
    assert old in text
    (folder / "run.yaml").write_text(text.replace(old, new, 1))
    assert loads_or_refuses(lambda: load_run(folder), AgentError) is None


@pytest.mark.parametrize(
    "old,new",
    [
        ("name: smoke", f"name: {BOMB}"),
        ("seeds: 2", f"seeds: {BOMB}"),
        ("tables: [algorithms]", f"tables: {BOMB}"),
        ("  max_steps: 200", f"  max_steps: {BOMB}"),
        ("episodes: 20", f"episodes: {BOMB}"),
        ("tables: [algorithms]", f"tables: [algorithms]\ngrid: {{p: {BOMB}}}"),
        ("tables: [algorithms]", f"tables: [algorithms]\ngrid: {{p: {SELF}}}"),
        ("tables: [algorithms]", f"tables: [algorithms]\ngrid: {{hidden: [{SELF}]}}"),
        ("algos: [ddqna, ppo]", "algos: [&x {algo: ddqna, grid: {hidden: [*x]}}]"),
        ("seeds: 2", "seeds: " + "7" * 5000),
    ],
)
def test_nasty_study(work, old, new):
    text = (ROOT / "assets" / "experiments" / "smoke.yaml").read_text()
    assert old in text
    path = work / "nasty-study.yaml"
    path.write_text(text.replace(old, new, 1))
    assert loads_or_refuses(lambda: load_study(path), AgentError) is None
