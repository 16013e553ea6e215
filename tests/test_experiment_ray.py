"""The ray backend: a study on a local Ray instance gives the local backend's numbers.

``main.py experiment --backend ray`` runs as a real process: Ray starts its own processes and
services, which should not outlive one test in the test process."""

from __future__ import annotations

import csv
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from inprocess import run_main

from agents.study.config import load_study
from agents.study.plan import expand
from agents.study.resume import run_is_finished

from conftest import ROOT, SMOKE, smoke_on_env_01

pytest.importorskip("ray")


def run_study(config: Path, out: Path, *extra: str) -> subprocess.CompletedProcess:
    env = {**os.environ, "RAY_USAGE_STATS_ENABLED": "0"}
    return subprocess.run(
        [sys.executable, "main.py", "experiment", str(config), "--out", str(out), "--workers", "2", *extra],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
        env=env,
    )


def metrics_without_seconds(path: Path) -> list[list[str]]:
    with path.open(encoding="utf-8", newline="") as handle:
        rows = list(csv.reader(handle))
    col = rows[0].index("seconds")
    return [row[:col] + row[col + 1 :] for row in rows]


@pytest.mark.slow
@pytest.mark.xdist_group("smoke")
def test_ray_backend_matches_local_backend(smoke_dir, tmp_path):
    # the smoke study's env-01 half on Ray (a DDQNA stack and two PPO jobs), against the same
    # runs of the whole study on the local backend (smoke_dir, conftest)
    local, ray_out = smoke_dir, tmp_path / "ray"
    config = smoke_on_env_01(tmp_path)
    result = run_study(config, ray_out, "--backend", "ray")
    assert result.returncode == 0, result.stderr[-3000:]
    assert "on ray with 2 workers" in result.stderr
    runs = expand(load_study(config), ray_out)
    assert len(runs) == 4
    for run in runs:
        assert run_is_finished(run), run.name
        ours = json.loads((ray_out / "runs" / run.name / "test.json").read_text())
        theirs = json.loads((local / "runs" / run.name / "test.json").read_text())
        for key in ("goal_rate", "steps_mean", "steps_sd", "end_reasons", "reward_mean", "visited_pct_mean"):
            assert ours[key] == theirs[key], (run.name, key)
        assert metrics_without_seconds(
            ray_out / "runs" / run.name / "metrics.csv"
        ) == metrics_without_seconds(local / "runs" / run.name / "metrics.csv"), run.name
    study = json.loads((ray_out / "study.json").read_text())
    assert study["complete"] and study["sessions"][-1]["backend"] == "ray"
    assert (ray_out / "report.md").is_file() and (ray_out / "results.csv").is_file()


def test_unreachable_ray_address_is_a_one_line_error(tmp_path):
    result = run_main(
        "experiment",
        str(SMOKE),
        "--out",
        str(tmp_path / "x"),
        "--backend",
        "ray",
        "--ray-address",
        "127.0.0.1:1",
    )
    assert result.returncode == 2, result.stderr[-2000:]
    assert "Traceback" not in result.stderr and "cannot start Ray at 127.0.0.1:1" in result.stderr
