"""The ``dropout`` test mode: a DQN-family network acting with its training dropout left on.

It must be seeded (the same test seed, the same actions), differ from the greedy test on a
network that has dropout, be refused where it means nothing, be recorded in what it writes, and
reach a study both for runs it trains and for finished runs it only tests again.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
import torch
from test_cli_agents import assert_one_line_error, main_py

from agents.learning.config import AgentConfig
from agents.learning.network import init_run_params
from agents.learning.policy import QPolicy
from agents.runs.evaluate import SUMMARY_KEYS, evaluate
from agents.study.config import load_study
from agents.study.dropout_table import training_check
from agents.study.plan import expand
from agents.study.retest import missing_tests, retest_finished

from conftest import ROOT, maze_from_rows

ENV01 = ROOT / "saves" / "mazes" / "paper" / "env-01.yaml"


def _weights(obs_dim: int = 2, hidden: int = 32, seed: int = 0) -> dict[str, torch.Tensor]:
    """A freshly initialised network as a ``model.pt`` tensor dict."""
    params = init_run_params(obs_dim, hidden, seed)
    return {
        f"layers.{i // 2}.{'weight' if i % 2 == 0 else 'bias'}": tensor for i, tensor in enumerate(params)
    }


def _actions(policy: QPolicy, observations: np.ndarray) -> list[int]:
    return [policy.act(obs) for obs in observations]


def test_dropout_policy_is_seeded_and_differs_from_greedy():
    weights = _weights()
    observations = np.random.default_rng(0).uniform(0, 1, size=(400, 2)).astype(np.float32)
    greedy = _actions(QPolicy(weights), observations)
    first = _actions(QPolicy(weights, dropout=0.1, seed=7), observations)
    again = _actions(QPolicy(weights, dropout=0.1, seed=7), observations)
    other = _actions(QPolicy(weights, dropout=0.1, seed=8), observations)
    assert first == again  # the same seed draws the same masks
    assert first != greedy  # the thinned network picks other moves on some observations
    assert first != other
    # a dropout of 0 is the greedy policy, and is named so
    assert _actions(QPolicy(weights, dropout=0.0, seed=7), observations) == greedy
    assert QPolicy(weights).test_mode == "greedy" and QPolicy(weights, dropout=0.1).test_mode == "dropout"


def test_dropout_mode_uses_the_runs_own_dropout():
    config = AgentConfig.for_algo("ddqna", dropout=0.25)
    policy = QPolicy.for_config(_weights(), config, mode="dropout", seed=1)
    assert policy.dropout == 0.25
    assert QPolicy.for_config(_weights(), config).dropout == 0.0
    with pytest.raises(ValueError, match="test mode"):
        QPolicy.for_config(_weights(), config, mode="sampled")


def test_evaluate_records_the_mode_and_repeats_a_dropout_test():
    maze = maze_from_rows(["S...", ".#..", "...G"])
    weights = _weights()

    def run(policy):
        return evaluate(policy, maze, episodes=5, seed=3, algo="ddqna", max_steps=30, record_paths=False)

    greedy = run(QPolicy(weights)).summary
    one, two = (run(QPolicy(weights, dropout=0.1, seed=3)).summary for _ in range(2))
    assert tuple(greedy) == SUMMARY_KEYS
    assert greedy["mode"] == "greedy" and one["mode"] == "dropout"
    strip = lambda s: {k: v for k, v in s.items() if k != "seconds_mean"}  # noqa: E731
    assert strip(one) == strip(two)


def test_test_command_dropout_mode(trained_run, tmp_path):
    run = tmp_path / "run"
    shutil.copytree(trained_run, run)
    greedy_before = (run / "test.json").read_bytes()
    proc = main_py("test", str(run), "--episodes", "6", "--seed", "2", "--mode", "dropout")
    assert proc.returncode == 0, proc.stderr
    # the run's own test.json stays its greedy test; the dropout test goes beside it
    assert (run / "test.json").read_bytes() == greedy_before
    summary = json.loads((run / "test_dropout.json").read_text())
    assert summary["mode"] == "dropout" and summary["episodes"] == 6 and summary["seed"] == 2
    # with --out it is that folder's test.json, recorded as a dropout test, and repeatable
    for out in ("a", "b"):
        proc = main_py(
            "test",
            str(run),
            "--episodes",
            "6",
            "--seed",
            "2",
            "--mode",
            "dropout",
            "--out",
            str(tmp_path / out),
        )
        assert proc.returncode == 0, proc.stderr
    a, b = (json.loads((tmp_path / out / "test.json").read_text()) for out in ("a", "b"))
    assert a["mode"] == "dropout"
    assert {k: v for k, v in a.items() if k != "seconds_mean"} == {
        k: v for k, v in b.items() if k != "seconds_mean"
    }


def test_dropout_mode_refused_where_it_means_nothing(trained_run, tmp_path):
    proc = main_py(
        "test", "astar-static", "--maze", str(ENV01), "--out", str(tmp_path / "p"), "--mode", "dropout"
    )
    assert_one_line_error(proc, "planner")
    proc = main_py("test", str(trained_run), "--mode", "sampled", "--out", str(tmp_path / "s"))
    assert_one_line_error(proc, "not 'sampled'")
    run = tmp_path / "run"
    shutil.copytree(trained_run, run)
    text = (run / "run.yaml").read_text()
    assert "dropout: 0.1" in text
    (run / "run.yaml").write_text(text.replace("dropout: 0.1", "dropout: 0.0"))
    proc = main_py("test", str(run), "--mode", "dropout", "--out", str(tmp_path / "z"))
    assert_one_line_error(proc, "without dropout")


def _study(tmp_path: Path, modes: str) -> Path:
    config = tmp_path / f"study-{modes or 'none'}.yaml"
    config.write_text(
        "format: ddqna-experiment/1\n"
        f"mazes: [{ENV01}]\n"
        "algos: [ddqna]\nseeds: [0]\nepisodes: 3\ntest_episodes: 4\n"
        "settings: {max_steps: 40, hidden: 16, batch_size: 8, learning_starts: 8}\n"
        + (f"test_modes: [{modes}]\n" if modes else "")
    )
    return config


def test_study_config_test_modes(tmp_path):
    assert load_study(_study(tmp_path, "")).test_modes == []
    assert load_study(_study(tmp_path, "dropout")).test_modes == ["dropout"]
    with pytest.raises(Exception, match="test_modes: must be a list of test modes among dropout"):
        load_study(_study(tmp_path, "greedy, sideways"))


@pytest.mark.slow
def test_study_runs_and_retests_in_dropout_mode(tmp_path):
    """A study asking for the dropout test writes it for the runs it trains; a study that asks
    for it only after its runs finished tests their saved networks, with the same figures."""
    with_modes, without = tmp_path / "with", tmp_path / "without"
    proc = main_py(
        "experiment", str(_study(tmp_path, "dropout")), "--out", str(with_modes), "--workers", "1", "--quiet"
    )
    assert proc.returncode == 0, proc.stderr
    trained = json.loads(next(with_modes.glob("runs/*/test_dropout.json")).read_text())
    greedy_rate = json.loads(next(with_modes.glob("runs/*/test.json")).read_text())["goal_rate"]
    assert trained["mode"] == "dropout"
    header = (with_modes / "results.csv").read_text().splitlines()[0].split(",")
    assert "dropout_goal_rate" in header and "test_mode" not in header
    report = (with_modes / "report.md").read_text()
    assert "## The test with dropout left on" in report
    section = report.split("## The test with dropout left on")[1].split("\n## ")[0]
    assert f"| env-01 | {100 * greedy_rate:.1f} | {100 * trained['goal_rate']:.1f} | 84.0 |" in section

    proc = main_py(
        "experiment", str(_study(tmp_path, "")), "--out", str(without), "--workers", "1", "--quiet"
    )
    assert proc.returncode == 0, proc.stderr
    assert not list(without.glob("runs/*/test_dropout.json"))
    study = load_study(_study(tmp_path, "dropout"))
    runs = expand(study, without)
    assert [missing_tests(r) for r in runs] == [["dropout"]]
    assert retest_finished(runs, {r.name for r in runs}) == [runs[0].name]
    retested = json.loads(next(without.glob("runs/*/test_dropout.json")).read_text())
    drop_time = lambda s: {k: v for k, v in s.items() if k != "seconds_mean"}  # noqa: E731
    assert drop_time(retested) == drop_time(trained)
    assert [missing_tests(r) for r in runs] == [[]]
    # the two folders trained the same run: the training check says so, and catches a change
    assert "every training column is equal" in training_check(with_modes, without)
    results = without / "results.csv"
    lines = results.read_text().splitlines()
    columns = lines[0].split(",")
    row = lines[1].split(",")
    row[columns.index("train_env_steps")] = "1"
    results.write_text("\n".join([lines[0], ",".join(row), *lines[2:]]) + "\n")
    assert "1 differ: " in training_check(with_modes, without)
