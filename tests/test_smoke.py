"""Smoke tests in CleanRL's manner: the real script, as a user runs it, on a tiny budget.

``python main.py train`` in a process of its own (imports, argument parsing, training, the
test, the files), a few episodes of a small network on the paper's first maze; the run folder
must hold everything a run promises and agree with the command line.
"""

from __future__ import annotations

import csv
import json
import subprocess
import sys

import yaml

from conftest import ROOT

ENV01 = ROOT / "saves" / "mazes" / "paper" / "env-01.yaml"
TINY = ["--set", "hidden=16", "--set", "batch_size=16", "--set", "learning_starts=16"]


def test_train_on_a_tiny_budget_through_the_real_script(tmp_path):
    out = tmp_path / "run"
    proc = subprocess.run(
        [sys.executable, str(ROOT / "main.py"), "train", str(ENV01), "--algo", "ddqna", "--episodes", "4"]
        + ["--seed", "3", "--test-episodes", "2", "--eval-every", "0", "--out", str(out), "--quiet", *TINY],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        env={"PATH": "/usr/bin:/bin", "OMP_NUM_THREADS": "1", "SDL_VIDEODRIVER": "dummy"},
    )
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr
    for name in ("run.yaml", "model.pt", "metrics.csv", "train.json", "test.json", "test_episodes.json"):
        assert (out / name).is_file(), name
    run = yaml.safe_load((out / "run.yaml").read_text())
    assert run["seed"] == 3 and run["config"]["algo"] == "ddqna" and run["config"]["hidden"] == 16
    with (out / "metrics.csv").open() as handle:
        assert [int(row["episode"]) for row in csv.DictReader(handle)] == [0, 1, 2, 3]
    summary = json.loads((out / "test.json").read_text())
    assert summary["episodes"] == 2 and summary["seed"] == 3 and summary["algo"] == "ddqna"
    assert 0.0 <= summary["goal_rate"] <= 1.0
