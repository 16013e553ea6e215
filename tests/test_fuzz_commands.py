"""The commands given fuzzed files and odd command-line values: ``plan``, ``test
astar-static``, ``test DIR``, ``train`` exit 0, or exit 2 with exactly one stderr line and no
traceback (the inputs: ``tests/fuzzing.py``).
"""

from __future__ import annotations

import random
import shutil
from pathlib import Path

import pytest
from fuzzing import BOMB, ENV01, MAZE_BYTES, NASTY_MAZES, command, loads_or_refuses, mutate, random_ops
from test_cli_agents import assert_one_line_error, main_py

from agents.errors import AgentError
from agents.learning.config import AgentConfig

# ---------------------------------------------------------------------------- the commands


def _assert_ok_or_one_line(proc, what: str) -> None:
    assert "Traceback" not in proc.stderr, f"{what}:\n{proc.stderr}"
    if proc.returncode != 0:
        assert proc.returncode == 2, f"{what}: exit {proc.returncode}\n{proc.stderr}"
        assert len([line for line in proc.stderr.splitlines() if line.strip()]) == 1, (
            f"{what}:\n{proc.stderr}"
        )


def _fuzzed_maze_files(folder: Path, count: int, seed: int) -> list[Path]:
    rng = random.Random(seed)
    files = []
    for i in range(count):
        data = mutate(rng.choice(MAZE_BYTES), random_ops(rng))
        path = folder / f"fuzz-{i:02d}.yaml"
        path.write_bytes(data)
        files.append(path)
    files.append(folder / "alias-bomb.yaml")
    files[-1].write_text(NASTY_MAZES["bomb in name"])
    return files


@pytest.mark.slow
def test_commands_given_fuzzed_maze_files(tmp_path):
    """``plan F`` for 20 fuzzed maze files (and an alias bomb), ``test astar-static --maze F`` for 8 of them."""
    files = _fuzzed_maze_files(tmp_path, 20, seed=7)
    outcomes = []
    for i, path in enumerate(files):
        proc = command("plan", str(path))
        _assert_ok_or_one_line(proc, f"plan {path.name}")
        outcomes.append(proc.returncode)
        if i % 3 == 0 or path.name == "alias-bomb.yaml":
            proc = command(
                "test",
                "astar-static",
                "--maze",
                str(path),
                "--episodes",
                "1",
                "--out",
                str(tmp_path / f"out-{i}"),
            )
            _assert_ok_or_one_line(proc, f"test astar-static --maze {path.name}")
    assert 2 in outcomes  # the fuzzer did produce broken files


@pytest.mark.slow
def test_test_command_given_fuzzed_run_folders(trained_run, tmp_path):
    """``test DIR --episodes 1`` for run folders with a mutated run.yaml or model.pt."""
    rng = random.Random(11)
    exits = []
    for i in range(4):
        folder = tmp_path / f"run-{i}"
        shutil.copytree(trained_run, folder)
        name = "run.yaml" if i % 2 == 0 else "model.pt"
        (folder / name).write_bytes(mutate((folder / name).read_bytes(), random_ops(rng, 4)))
        proc = command("test", str(folder), "--episodes", "1")
        _assert_ok_or_one_line(proc, f"test {folder.name} ({name} mutated)")
        exits.append(proc.returncode)
    assert 2 in exits


@pytest.mark.slow
def test_test_command_given_alias_bomb_run_yaml(trained_run, tmp_path):
    folder = tmp_path / "bomb"
    shutil.copytree(trained_run, folder)
    text = (folder / "run.yaml").read_text()
    (folder / "run.yaml").write_text(text.replace("format: ddqna-run/1", f"format: {BOMB}", 1))
    assert_one_line_error(command("test", str(folder), "--episodes", "1"), "aliases")


# ---------------------------------------------------------------------------- odd command-line values


def test_config_loaders_refuse_odd_yaml(tmp_path):
    """``--config FILE`` and ``--set KEY=VALUE`` go through YAML too."""
    from agents.learning.config import parse_overrides

    for value in ("[", "{a: ", "&s [*s]", "1" * 5000, "2024-13-45", BOMB):
        result = loads_or_refuses(lambda: parse_overrides([f"hidden={value}"]), AgentError)
        if result is not None:  # parsed to something: AgentConfig refuses it
            loads_or_refuses(lambda: AgentConfig.for_algo("ddqna", **result), AgentError)
    config = tmp_path / "config.yaml"
    for text in (
        "1: 2\n",
        "hidden: " + BOMB + "\n",
        "[" * 5000 + "]" * 5000 + "\n",
        "hidden: &s [*s]\n",
        "- a\n",
    ):
        config.write_text(text)
        assert loads_or_refuses(lambda: AgentConfig.from_yaml(config), AgentError) is None


@pytest.mark.slow
def test_command_line_values_that_were_tracebacks(tmp_path):
    assert_one_line_error(
        main_py("train", ENV01, "--seed", "-1", "--out", str(tmp_path / "a"), "--quiet"), "non-negative"
    )
    assert_one_line_error(
        main_py("test", "astar-static", "--maze", ENV01, "--seed", "-1", "--out", str(tmp_path / "b")),
        "non-negative",
    )
    assert_one_line_error(
        main_py("train", ENV01, "--set", "hidden=[", "--out", str(tmp_path / "c"), "--quiet"), "--set"
    )
    (tmp_path / "c.yaml").write_text("1: 2\n")
    assert_one_line_error(
        main_py(
            "train", ENV01, "--config", str(tmp_path / "c.yaml"), "--out", str(tmp_path / "d"), "--quiet"
        ),
        "c.yaml",
    )
    assert not any((tmp_path / name).exists() for name in "abcd")
