"""agents.learning.periodic_eval: greedy test episodes during training, without touching training's draws."""

from __future__ import annotations

import csv

import numpy as np
import pytest
import torch

from agents.learning.config import AgentConfig
from agents.learning.periodic_eval import PeriodicEvaluator, eval_csv_text, read_eval_csv
from agents.learning.policy import QPolicy
from agents.learning.trainer import Trainer
from agents.runs.evaluate import evaluate
from agents.runs.jobs import RunSpec, train_dqn_batch
from sim.maze import Maze

from conftest import ROOT

ENV01 = ROOT / "saves" / "mazes" / "paper" / "env-01.yaml"
SMALL = {"hidden": 16, "batch_size": 8, "learning_starts": 16}


def _train(episodes: int, evaluate_every: int | None):
    """Train on env-01 for ``episodes``, evaluating every ``evaluate_every`` episodes (None: never)."""
    torch.manual_seed(123)  # anything that leaks into torch's global RNG would show as a difference
    cfg = AgentConfig.for_algo("ddqna", episodes=episodes, **SMALL)
    maze = Maze.load(ENV01)
    trainer = Trainer.single(maze, cfg, seed=4)
    evaluator = (
        PeriodicEvaluator(maze, cfg, seed=4, every=evaluate_every, episodes=3) if evaluate_every else None
    )
    while not trainer.finished:
        for result in trainer.step():
            if result.episode_done and evaluator is not None and evaluator.due(result.episode + 1):
                evaluator.start(trainer.weights(0), result.episode + 1)
                while evaluator.advance(7) is None:  # in small slices, as the GUI does
                    pass
    history = [{k: v for k, v in row.items() if k != "seconds"} for row in trainer.runs[0].history]
    return history, trainer.weights(0), evaluator


def test_training_is_bit_identical_with_evaluation_on_or_off():
    plain_history, plain_weights, _ = _train(12, None)
    eval_history, eval_weights, evaluator = _train(12, 4)
    assert [row["episode"] for row in evaluator.rows] == [4, 8, 12]
    assert plain_history == eval_history
    for key in plain_weights:
        assert torch.equal(plain_weights[key], eval_weights[key]), key


def test_an_evaluation_is_the_greedy_policy_on_its_own_seed():
    """The row matches agents.runs.evaluate's test of the same weights with the evaluator's seed (argmax Q, no A*)."""
    cfg = AgentConfig.for_algo("ddqna", episodes=6, **SMALL)
    maze = Maze.load(ENV01)
    trainer = Trainer.single(maze, cfg, seed=2)
    trainer.run_to_end()
    evaluator = PeriodicEvaluator(maze, cfg, seed=2, every=6, episodes=5)
    row = evaluator.run(trainer.weights(0), 6)
    reference = evaluate(
        QPolicy.for_config(trainer.weights(0), cfg),
        maze,
        episodes=5,
        seed=evaluator.seed,
        algo="ddqna",
        reward=cfg.reward,
        **cfg.env_options(),
    )
    assert row["goal_rate"] == reference.summary["goal_rate"]
    assert np.isclose(row["steps_mean"], reference.summary["steps_mean"])
    assert np.isclose(row["reward_mean"], reference.summary["reward_mean"])
    assert evaluator.seed != 2  # not the final test's seed


def test_due_once_per_multiple():
    cfg = AgentConfig.for_algo("ddqna", episodes=6, **SMALL)
    evaluator = PeriodicEvaluator(Maze.load(ENV01), cfg, seed=0, every=3, episodes=1)
    assert [n for n in range(8) if evaluator.due(n)] == [3, 6]
    evaluator.rows.append({"episode": 3})
    assert not evaluator.due(3)


def test_train_dqn_batch_writes_eval_csv(tmp_path):
    cfg = AgentConfig.for_algo("ddqna", episodes=10, **SMALL)
    spec = RunSpec(
        maze=Maze.load(ENV01),
        config=cfg,
        seed=1,
        out_dir=tmp_path / "run",
        test_episodes=2,
        eval_every=5,
        eval_episodes=2,
    )
    train_dqn_batch([spec])
    rows = read_eval_csv(tmp_path / "run")
    assert [r["episode"] for r in rows] == [5, 10] and all(r["test_episodes"] == 2 for r in rows)
    with open(tmp_path / "run" / "eval.csv") as handle:
        assert list(next(csv.reader(handle))) == [
            "episode",
            "test_episodes",
            "goal_rate",
            "reward_mean",
            "steps_mean",
            "collisions",
        ]
    assert (tmp_path / "run" / "eval.csv").read_text() == eval_csv_text(rows)


@pytest.mark.slow
def test_the_train_command_writes_eval_csv_and_plots_it(tmp_path):
    from test_cli_agents import train_tiny_run

    out = train_tiny_run(tmp_path / "r", "--test-episodes", "2", "--eval-every", "10", "--eval-episodes", "3")
    rows = read_eval_csv(out)
    assert [r["episode"] for r in rows] == [10, 20] and all(r["test_episodes"] == 3 for r in rows)
    assert (out / "plots" / "learning.png").is_file()
