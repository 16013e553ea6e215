"""The shipped seeing agent (``saves/agents/``): tensors only and small, it loads, ``test
seeing-agent`` reaches it without writing into its folder, and it crosses a fixed set of mazes
no training saw at the rate its results page states, within a binomial tolerance."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import pytest
import torch
import yaml

from agents.runs.folder import load_run, run_fingerprint
from agents.runs.shipped import SEEING_AGENT, SHIPPED_DIR, is_shipped, ship
from sim.families import parse_family

ROOT = Path(__file__).resolve().parents[1]
#: The check set the results quote: mazes no training or tuning used, test seed 0.
RESULTS = ROOT / "docs" / "results" / "findings" / "seeing-agent.md"
CHECK_SPEC = "random:10x10:density=0.2:dynamic=1:count=20:seed=500000"
CHECK_EPISODES = 5


def stated_check_rate() -> int:
    """The goal count of 100 the results page states for the check set."""
    text = RESULTS.read_text(encoding="utf-8")
    found = re.search(
        r"On the check set of `tests/test_shipped_agent.py`.*?: (\d+) of 100 episodes\s+reach the goal",
        text,
        re.S,
    )
    assert found, f"{RESULTS.name} states the shipped agent's rate on the check set"
    return int(found.group(1))


def test_the_shipped_folder_is_two_small_files_of_tensors():
    files = sorted(p.name for p in SEEING_AGENT.iterdir())
    assert files == ["model.pt", "run.yaml"]
    size = (SEEING_AGENT / "model.pt").stat().st_size
    assert size < 512 * 1024, f"model.pt is {size} bytes"
    weights = torch.load(SEEING_AGENT / "model.pt", weights_only=True)  # tensors only, or this raises
    assert all(isinstance(t, torch.Tensor) for t in weights.values())
    run = load_run(SEEING_AGENT)
    assert run.config.obs == "local" and run.config.action_mask
    meta = yaml.safe_load((SEEING_AGENT / "run.yaml").read_text())
    assert meta["fingerprint"] == run_fingerprint(run.maze, run.config, run.seed, meta["family"])


@pytest.mark.slow
def test_the_shipped_agent_reaches_the_goal_at_the_stated_rate():
    from agents.runs.evaluate import evaluate_family

    run = load_run(SEEING_AGENT)
    summary = evaluate_family(
        run.policy,
        parse_family(CHECK_SPEC),
        episodes=CHECK_EPISODES,
        seed=0,
        algo=run.config.algo,
        family=CHECK_SPEC,
        reward=run.config.reward,
        **run.config.env_options(),
    )
    n = summary["episodes"]
    goals = round(summary["goal_rate"] * n)
    stated = stated_check_rate()
    p = stated / n
    tolerance = 3 * math.sqrt(n * p * (1 - p)) + 1  # three binomial sd: other CPUs round differently
    assert n == 100 and abs(goals - stated) <= tolerance, (goals, stated, tolerance)


def test_test_reaches_the_shipped_agent_by_name_and_leaves_its_folder_alone(tmp_path):
    from test_cli_agents import main_py

    before = {p.name: p.read_bytes() for p in SEEING_AGENT.iterdir()}
    maze = ROOT / "saves" / "mazes" / "paper" / "env-01.yaml"
    proc = main_py(
        "test", "seeing-agent", "--maze", str(maze), "--episodes", "3", "--out", str(tmp_path / "t")
    )
    assert proc.returncode == 0, proc.stderr
    assert json.loads((tmp_path / "t" / "test.json").read_text())["episodes"] == 3
    assert {p.name: p.read_bytes() for p in SEEING_AGENT.iterdir()} == before
    assert is_shipped(SEEING_AGENT / "model.pt") and not is_shipped(tmp_path)


def test_ship_copies_only_the_settings_and_the_network(tmp_path, monkeypatch):
    import agents.runs.shipped as shipped

    run = tmp_path / "run"
    run.mkdir()
    for name in ("run.yaml", "model.pt"):
        (run / name).write_bytes((SEEING_AGENT / name).read_bytes())
    (run / "metrics.csv").write_text("episode\n")
    monkeypatch.setattr(shipped, "SHIPPED_DIR", tmp_path / "agents")
    target = ship(run)
    assert target.parent == tmp_path / "agents" and SHIPPED_DIR != tmp_path / "agents"
    assert sorted(p.name for p in target.iterdir()) == ["model.pt", "run.yaml"]
    (run / "model.pt").write_bytes(b"not a model")
    with pytest.raises(Exception, match="model.pt"):
        ship(run)
    assert (target / "model.pt").read_bytes() == (SEEING_AGENT / "model.pt").read_bytes()


def test_without_out_a_shipped_agent_is_tested_into_saves_runs_tests(tmp_path):
    from agents.runs.folder import RUNS_ROOT
    from app.commands.evaluate.work import _default_out

    assert _default_out("seeing-agent", SEEING_AGENT) == RUNS_ROOT / "tests" / "seeing-agent"
    assert _default_out(str(SEEING_AGENT), SEEING_AGENT) == RUNS_ROOT / "tests" / SEEING_AGENT.name
    assert _default_out(str(tmp_path), tmp_path) == tmp_path  # any other run: its own folder


def test_shipping_a_folder_that_is_no_run_is_one_line_and_exit_2(tmp_path, capsys):
    from agents.runs.shipped import main

    assert main([str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and err.count("\n") == 1 and "Traceback" not in err
