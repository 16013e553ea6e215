"""The train / test / bench commands and the demo job through the real entry point; unsafe and
broken run folders. Most calls run ``main.main`` in this process (``tests/inprocess.py``);
the exit code of a real ``main.py`` process, same seeds across processes and SIGKILL use one."""

from __future__ import annotations

import csv
import json
import os
import pickle
import shutil
import signal
import subprocess
from pathlib import Path

import pytest
import torch
from inprocess import main_process, run_main, start_gated, wait_ready

from conftest import ROOT

ENV01 = str(ROOT / "saves" / "mazes" / "paper" / "env-01.yaml")
ENV09 = str(ROOT / "saves" / "mazes" / "paper" / "env-09-k1.yaml")
SMALL = ["--set", "hidden=16", "--set", "batch_size=16", "--set", "learning_starts=16"]


def main_py(*args: str) -> subprocess.CompletedProcess:
    """Run ``python main.py ARGS`` (in this process) and capture its output."""
    return run_main(*args)


def assert_one_line_error(proc: subprocess.CompletedProcess, fragment: str) -> None:
    """Exit 2, one stderr line containing ``fragment``, no traceback."""
    assert proc.returncode == 2, proc.stderr
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, proc.stderr
    assert fragment in lines[0]
    assert "Traceback" not in proc.stderr


def train_tiny_run(out: Path, *extra: str) -> Path:
    """Train a 20-episode DDQNA run on env-01 (seed 1, small network) into ``out``."""
    proc = main_py(
        "train",
        ENV01,
        "--algo",
        "ddqna",
        "--episodes",
        "20",
        "--seed",
        "1",
        "--out",
        str(out),
        "--quiet",
        *SMALL,
        *extra,
    )
    assert proc.returncode == 0, proc.stderr
    return out


def test_train_writes_a_complete_run(trained_run):
    for name in ("run.yaml", "model.pt", "metrics.csv", "train.json", "test.json", "plots/learning.png"):
        assert (trained_run / name).is_file(), name
    with open(trained_run / "metrics.csv") as handle:
        rows = list(csv.DictReader(handle))
    assert list(rows[0]) == [
        "episode",
        "steps",
        "reward",
        "reason",
        "visited_pct",
        "epsilon",
        "loss_mean",
        "astar_share",
        "seconds",
    ]
    assert [int(r["episode"]) for r in rows] == list(range(20))
    train = json.loads((trained_run / "train.json").read_text())
    for key in ("env_steps", "updates", "wall_seconds", "steps_per_second"):
        assert key in train
    weights = torch.load(trained_run / "model.pt", weights_only=True)
    assert all(isinstance(v, torch.Tensor) for v in weights.values())


def test_test_command_writes_test_json(trained_run, tmp_path):
    run = tmp_path / "run"
    shutil.copytree(trained_run, run)  # the trained run is shared: tests change copies only
    proc = main_py("test", str(run), "--episodes", "7", "--seed", "3")
    assert proc.returncode == 0, proc.stderr
    summary = json.loads((run / "test.json").read_text())
    assert summary["episodes"] == 7 and summary["seed"] == 3 and summary["algo"] == "ddqna"
    assert sum(summary["end_reasons"].values()) == 7


def test_planner_test_command(tmp_path):
    proc = main_py(
        "test",
        "astar-static",
        "--maze",
        ENV01,
        "--episodes",
        "10",
        "--seed",
        "0",
        "--out",
        str(tmp_path / "p"),
    )
    assert proc.returncode == 0, proc.stderr
    summary = json.loads((tmp_path / "p" / "test.json").read_text())
    assert summary["algo"] == "astar-static" and summary["episodes"] == 10


def test_malicious_model_is_refused_and_never_runs(trained_run, tmp_path):
    """A model.pt whose pickle would create a file when unpickled: test refuses it, exit 2."""
    bad = tmp_path / "bad"
    bad.mkdir()
    for name in ("run.yaml",):
        (bad / name).write_bytes((trained_run / name).read_bytes())
    marker = tmp_path / "pwned"

    class Exploit:
        def __reduce__(self):
            return (os.system, (f"touch {marker}",))

    with open(bad / "model.pt", "wb") as handle:
        pickle.dump({"layers.0.weight": Exploit()}, handle)
    proc = main_py("test", str(bad), "--episodes", "2")
    assert_one_line_error(proc, "model.pt")
    assert not marker.exists()
    # the same payload inside torch's zip format
    torch.save({"x": Exploit()}, bad / "model.pt")
    assert marker.exists() is False
    proc = main_py("test", str(bad), "--episodes", "2")
    assert_one_line_error(proc, "model.pt")
    assert not marker.exists()


def test_run_for_another_maze_size_is_refused(trained_run):
    proc = main_py("test", str(trained_run), "--episodes", "2", "--maze", ENV09)
    assert_one_line_error(proc, "12x12")


def test_corrupt_run_folders(trained_run, tmp_path):
    broken = tmp_path / "broken"
    broken.mkdir()
    (broken / "run.yaml").write_bytes((trained_run / "run.yaml").read_bytes())
    (broken / "model.pt").write_bytes((trained_run / "model.pt").read_bytes()[:300])  # truncated
    assert_one_line_error(main_py("test", str(broken), "--episodes", "1"), "model.pt")
    (broken / "model.pt").unlink()
    assert_one_line_error(main_py("test", str(broken), "--episodes", "1"), "model.pt: missing")
    (broken / "run.yaml").write_text(
        (trained_run / "run.yaml").read_text().replace("ddqna-run/1", "ddqna-run/9")
    )
    assert_one_line_error(main_py("test", str(broken), "--episodes", "1"), "format")
    assert_one_line_error(main_py("test", str(tmp_path / "nope"), "--episodes", "1"), "no such run folder")


def test_network_that_does_not_fit_the_observation(trained_run, tmp_path):
    bad = tmp_path / "mismatch"
    bad.mkdir()
    (bad / "run.yaml").write_text(
        (trained_run / "run.yaml").read_text().replace("obs: position", "obs: local")
    )
    (bad / "model.pt").write_bytes((trained_run / "model.pt").read_bytes())
    assert_one_line_error(main_py("test", str(bad), "--episodes", "1"), "inputs")


@pytest.mark.slow
def test_same_seed_same_metrics(tmp_path):
    """ddqna, 30 episodes, same maze and seed: metrics.csv identical except the seconds column,
    between a fresh ``main.py`` process and a call in this one (which has run other tests)."""
    outs = []
    for i, run in enumerate((main_process, main_py)):
        out = tmp_path / f"r{i}"
        proc = run(
            "train",
            ENV01,
            "--algo",
            "ddqna",
            "--episodes",
            "30",
            "--seed",
            "7",
            "--out",
            str(out),
            "--test-episodes",
            "0",
            "--quiet",
            *SMALL,
        )
        assert proc.returncode == 0, proc.stderr
        with open(out / "metrics.csv") as handle:
            outs.append([{k: v for k, v in row.items() if k != "seconds"} for row in csv.DictReader(handle)])
    assert len(outs[0]) == 30 and outs[0] == outs[1]


@pytest.mark.slow
def test_sigkill_then_resume_matches_uninterrupted(tmp_path):
    """Kill training with SIGKILL after a checkpoint, resume: full episodes, no gaps, same weights."""
    args = [
        "--algo",
        "ddqna",
        "--episodes",
        "30",
        "--seed",
        "4",
        "--test-episodes",
        "0",
        "--quiet",
        "--checkpoint-every",
        "15",
        *SMALL,
    ]
    killed = tmp_path / "killed"
    proc = start_gated("checkpoint", "train", ENV01, "--out", str(killed), *args)
    try:
        wait_ready(proc)  # the checkpoint at episode 15 is written; training waits at the next step
        proc.send_signal(signal.SIGKILL)
    finally:
        proc.kill()
        proc.communicate()
    assert proc.returncode == -signal.SIGKILL
    assert (killed / "checkpoint" / "checkpoint.pt").is_file() and not (killed / "model.pt").exists()
    resumed = main_py("train", "--resume", str(killed), "--quiet", "--test-episodes", "0")
    assert resumed.returncode == 0, resumed.stderr
    straight = tmp_path / "straight"
    assert main_py("train", ENV01, "--out", str(straight), *args).returncode == 0
    with open(killed / "metrics.csv") as handle:
        episodes = [int(r["episode"]) for r in csv.DictReader(handle)]
    assert episodes == list(range(30))
    a = torch.load(killed / "model.pt", weights_only=True)
    b = torch.load(straight / "model.pt", weights_only=True)
    assert a.keys() == b.keys() and all(torch.equal(a[k], b[k]) for k in a)
    again = main_py("train", "--resume", str(killed))
    assert_one_line_error(again, "already finished")


def test_bad_train_input():
    # a real process: main.py's own exit code and stderr, not only main()'s
    assert_one_line_error(main_process("train", ENV01, "--algo", "sarsa"), "unknown algo")
    assert_one_line_error(main_py("train", ENV01, "--set", "replay_size=999999999"), "replay_size")
    assert_one_line_error(main_py("train", str(ROOT / "README.md")), "README.md")


def test_bench_quick_prints_json():
    proc = main_py("bench", "--only", "env,guidance", "--quick")
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    assert (
        data["env"]["steps_per_second"] > 0
        and set(data["guidance"]) >= {"speedup", "table_lookups_per_second"}
        and data["machine"]
    )
    assert_one_line_error(main_py("bench", "--only", "nope"), "unknown section")
