"""Corrupt run folders from the command line.

``tests/test_cli_agents.py`` already covers a truncated ``model.pt``, a missing ``model.pt``,
a wrong ``run.yaml`` format version, a missing folder, a run for another maze size, an
observation mismatch and unpickling payloads. These add the rest: damaged or odd
``run.yaml`` and ``model.pt`` files for ``test DIR``, and damaged checkpoints for
``train --resume DIR``. Each must give one clear stderr line and exit 2, never a traceback.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import Callable

import pytest
import torch
from test_cli_agents import assert_one_line_error, main_py

from conftest import ROOT

ENV01 = str(ROOT / "saves" / "mazes" / "paper" / "env-01.yaml")


def _half(path: Path) -> None:
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])


def _into_folder(path: Path) -> None:
    path.unlink()
    path.mkdir()
    (path / "inside").write_text("x")


def _edit_weights(change: Callable[[dict], object]) -> Callable[[Path], None]:
    def edit(folder: Path) -> None:
        weights = torch.load(folder / "model.pt", weights_only=True)
        result = change(weights)
        torch.save(weights if result is None else result, folder / "model.pt")

    return edit


def _edit_text(name: str, old: str, new: str) -> Callable[[Path], None]:
    def edit(folder: Path) -> None:
        text = (folder / name).read_text()
        assert old in text, old
        (folder / name).write_text(text.replace(old, new, 1))

    return edit


#: name -> (how to damage the run folder, fragment of the one-line error)
TEST_CORRUPTIONS: dict[str, tuple[Callable[[Path], None], str]] = {
    "run.yaml truncated": (lambda f: _half(f / "run.yaml"), "run.yaml"),
    "run.yaml empty": (lambda f: (f / "run.yaml").write_bytes(b""), "run.yaml"),
    "run.yaml is a folder": (lambda f: _into_folder(f / "run.yaml"), "run.yaml"),
    "run.yaml not UTF-8": (
        lambda f: (f / "run.yaml").write_bytes(
            (f / "run.yaml").read_bytes().replace(b"env-01", b"env-\xe901")
        ),
        "run.yaml",
    ),
    "run.yaml negative seed": (
        _edit_text("run.yaml", "\nseed: 1\n", "\nseed: -1\n"),
        "seed must be a non-negative integer",
    ),
    "run.yaml maze unsolvable": (
        _edit_text("run.yaml", "  - '#.........'", "  - '##########'"),
        "cannot be reached",
    ),
    "model.pt empty": (lambda f: (f / "model.pt").write_bytes(b""), "model.pt"),
    "model.pt is a folder": (lambda f: _into_folder(f / "model.pt"), "is a folder"),
    "model.pt a tensor missing": (
        _edit_weights(lambda w: w.__delitem__("layers.2.bias")),
        "'layers.2.bias' is missing",
    ),
    "model.pt an extra tensor": (
        _edit_weights(lambda w: w.update({"layers.4.weight": torch.zeros(8, 8)})),
        "layers.4.weight",
    ),
    "model.pt a layer reshaped": (
        _edit_weights(lambda w: w.update({"layers.1.weight": torch.zeros(16, 5)})),
        "damaged",
    ),
    "model.pt integer tensors": (
        _edit_weights(lambda w: w.update({"layers.0.weight": w["layers.0.weight"].long()})),
        "not floating point",
    ),
    "model.pt a list": (_edit_weights(lambda w: [1, 2]), "flat dict of tensors"),
}


@pytest.mark.slow
@pytest.mark.parametrize("name", list(TEST_CORRUPTIONS))
def test_test_command_refuses_a_corrupt_run(trained_run, tmp_path, name):
    damage, fragment = TEST_CORRUPTIONS[name]
    folder = tmp_path / "run"
    shutil.copytree(trained_run, folder)
    damage(folder)
    assert_one_line_error(main_py("test", str(folder), "--episodes", "1"), fragment)


def _unfinished(trained_run: Path, tmp_path: Path) -> Path:
    """A copy of the run as if it had been killed after its checkpoint at episode 10."""
    folder = tmp_path / "run"
    shutil.copytree(trained_run, folder)
    (folder / "train.json").unlink()
    (folder / "model.pt").unlink()
    return folder


def _edit_checkpoint(change: Callable[[dict, dict], None]) -> Callable[[Path], None]:
    def edit(folder: Path) -> None:
        path = folder / "checkpoint" / "checkpoint.pt"
        data = torch.load(path, weights_only=True)
        meta = json.loads(data["meta"])
        change(data, meta)
        data["meta"] = json.dumps(meta)
        torch.save(data, path)

    return edit


RESUME_CORRUPTIONS: dict[str, tuple[Callable[[Path], None], str]] = {
    "checkpoint.pt truncated": (
        lambda f: _half(f / "checkpoint" / "checkpoint.pt"),
        "damaged or not a checkpoint",
    ),
    "checkpoint.pt empty": (
        lambda f: (f / "checkpoint" / "checkpoint.pt").write_bytes(b""),
        "damaged or not a checkpoint",
    ),
    "checkpoint.pt is a folder": (
        lambda f: _into_folder(f / "checkpoint" / "checkpoint.pt"),
        "checkpoint.pt",
    ),
    "checkpoint of a wider network": (
        _edit_text("run.yaml", "  hidden: 16", "  hidden: 32"),
        "other settings than",
    ),
    "checkpoint contents damaged": (
        _edit_checkpoint(lambda d, m: m["runs"][0].pop("epsilon")),
        "epsilon",
    ),
    "checkpoint of another seed": (
        _edit_text("run.yaml", "\nseed: 1\n", "\nseed: 2\n"),
        "other settings than",
    ),
    "run.yaml truncated": (lambda f: _half(f / "run.yaml"), "run.yaml"),
    # a phase no motion can be in (a bounce's heading 99) was an IndexError at the first step
    "an obstacle's phase out of range": (
        _edit_checkpoint(lambda d, m: m["runs"][0]["env"]["patrol_index"].__setitem__(0, 99)),
        "patrol_index: obstacle 0's phase (99, 1)",
    ),
}


@pytest.mark.slow
@pytest.mark.parametrize("name", list(RESUME_CORRUPTIONS))
def test_resume_refuses_a_damaged_checkpoint(trained_run, tmp_path, name):
    damage, fragment = RESUME_CORRUPTIONS[name]
    folder = _unfinished(trained_run, tmp_path)
    damage(folder)
    assert_one_line_error(
        main_py("train", "--resume", str(folder), "--quiet", "--test-episodes", "0"), fragment
    )
    assert not (folder / "model.pt").exists()


def test_resume_of_an_intact_checkpoint_still_works(trained_run, tmp_path):
    folder = _unfinished(trained_run, tmp_path)
    proc = main_py("train", "--resume", str(folder), "--quiet", "--test-episodes", "0")
    assert proc.returncode == 0, proc.stderr
    assert json.loads((folder / "train.json").read_text())["episodes"] == 20


@pytest.mark.slow
def test_screenshot_with_a_damaged_test_episodes_json(trained_run, tmp_path):
    """A broken test_episodes.json is not used: one greedy episode is run instead, no traceback."""
    folder = tmp_path / "run"
    shutil.copytree(trained_run, folder)
    (folder / "test_episodes.json").write_text('{"format": "ddqna-test-episodes/1", "episodes": [1, [2]]}')
    proc = main_py(
        "--no-display",
        "screenshot",
        ENV01,
        "--run",
        str(folder),
        "--out",
        str(tmp_path / "s.png"),
        "--cell",
        "8",
    )
    assert proc.returncode == 0 and "Traceback" not in proc.stderr, proc.stderr
    assert (tmp_path / "s.png").read_bytes()[:4] == b"\x89PNG"


def _overflow_adam(data: dict, meta: dict) -> None:
    """One entry of Adam's second moment at +inf, as a diverging run leaves it."""

    def first(value):
        if isinstance(value, dict):
            if isinstance(value.get("exp_avg_sq"), torch.Tensor):
                return value["exp_avg_sq"]
            return next((t for t in map(first, value.values()) if t is not None), None)
        if isinstance(value, (list, tuple)):
            return next((t for t in map(first, value) if t is not None), None)
        return None

    moment = first(data["learner"]["optimizer"])
    assert moment is not None, "no Adam second moment in the checkpoint"
    moment.view(-1)[0] = float("inf")


def test_resume_carries_on_from_overflowed_adam_moments(trained_run, tmp_path):
    """A diverging run's Adam state is its own, not damage: the resume trains on from it."""
    folder = _unfinished(trained_run, tmp_path)
    _edit_checkpoint(_overflow_adam)(folder)
    proc = main_py("train", "--resume", str(folder), "--quiet", "--test-episodes", "0")
    assert proc.returncode == 0, proc.stderr
    assert json.loads((folder / "train.json").read_text())["episodes"] == 20
