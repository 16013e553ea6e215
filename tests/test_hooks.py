"""agents.runs.hooks: the episode hooks the ``train`` command's loop and the app's controller share."""

from __future__ import annotations

import pytest
import torch

from agents.learning.config import AgentConfig
from agents.learning.trainer import Trainer
from agents.runs import interrupts
from agents.runs.hooks import (
    CheckpointHook,
    EpisodeHook,
    EvaluationHook,
    InterruptHook,
    RunClock,
    end_of_step,
    evaluator_for,
    run_loop,
)
from sim.maze import Maze

from conftest import ROOT

ENV01 = ROOT / "saves" / "mazes" / "paper" / "env-01.yaml"
SMALL = {"hidden": 16, "batch_size": 8, "learning_starts": 16, "max_steps": 40}


def _trainer(episodes: int = 4, seeds=(3,)) -> Trainer:
    maze = Maze.load(ENV01)
    cfg = AgentConfig.for_algo("ddqna", episodes=episodes, **SMALL)
    return Trainer([maze] * len(seeds), [cfg] * len(seeds), list(seeds))


class Log(EpisodeHook):
    """Writes down what it is called with; stops the loop after episode ``stop_after`` (1-based)."""

    def __init__(self, log: list, name: str, stop_after: int | None = None):
        self.log, self.name, self.stop_after = log, name, stop_after

    def on_episode_end(self, trainer, result) -> bool:
        self.log.append((self.name, result.run, result.episode))
        return self.stop_after is not None and result.episode + 1 >= self.stop_after

    def on_run_end(self, trainer, result) -> None:
        self.log.append((self.name, "end", result.run))


def test_hooks_see_every_episode_in_their_order_then_the_run_end():
    log: list = []
    trainer = _trainer(episodes=2)
    run_loop(trainer, [Log(log, "a"), Log(log, "b")])
    assert log == [("a", 0, 0), ("b", 0, 0), ("a", 0, 1), ("b", 0, 1), ("a", "end", 0), ("b", "end", 0)]
    assert trainer.finished


def test_a_hook_that_asks_to_stop_ends_the_loop_after_that_step_and_the_others_still_see_it():
    log: list = []
    trainer = _trainer(episodes=5)
    run_loop(trainer, [Log(log, "stop", stop_after=2), Log(log, "other")])
    assert not trainer.finished and trainer.runs[0].episode == 2
    assert log[-2:] == [("stop", 0, 1), ("other", 0, 1)]
    assert end_of_step([Log([], "x")], trainer, []) is False


def test_training_is_the_same_with_or_without_hooks_and_evaluation_at_once_or_in_slices():
    """Hooks draw nothing from the trainer's generators; the app's background evaluation
    (advanced a few steps at a time) writes the same rows as the command's at once."""
    maze = Maze.load(ENV01)
    results = []
    for background in (None, False, True):
        torch.manual_seed(7)  # a hook drawing from torch's global generator would show
        trainer = _trainer(episodes=4)
        cfg = trainer.runs[0].config
        hooks = []
        if background is not None:
            hooks = [EvaluationHook({0: evaluator_for(maze, cfg, 3, 2, 2)}, background=background)]
        run_loop(trainer, hooks)
        if hooks and background:
            evaluator = hooks[0].evaluators[0]
            while evaluator.running:
                evaluator.advance(3)
        weights = trainer.weights(0)
        results.append((weights, hooks[0].rows(0) if hooks else None))
    (plain, _), (once, rows_once), (slices, rows_slices) = results
    assert all(torch.equal(plain[k], once[k]) and torch.equal(plain[k], slices[k]) for k in plain)
    assert [r["episode"] for r in rows_once] == [2, 4] and rows_once == rows_slices
    assert evaluator_for(maze, cfg, 3, 0, 2) is None  # every 0: off


def test_a_checkpoint_every_k_episodes_of_any_run_but_not_once_training_is_done(tmp_path, monkeypatch):
    written = []
    hook = CheckpointHook(tmp_path / "checkpoint", 2, ["a", "b"], RunClock([0.0, 0.0]))
    monkeypatch.setattr(hook, "save", lambda trainer: written.append([s.episode for s in trainer.runs]))
    run_loop(_trainer(episodes=4, seeds=(1, 2)), [hook])
    # each run at episodes 2 and 4, but the last run's 4th: training is done, the run folders follow
    assert len(written) == 3 and sorted(written[-1])[1] == 4 and sorted(written[-1])[0] < 4
    assert all(2 in episodes or 4 in episodes for episodes in written)


def test_an_interrupt_between_steps_writes_the_checkpoint_and_says_how_to_continue(tmp_path, monkeypatch):
    trainer = _trainer(episodes=3)
    checkpoint = CheckpointHook(
        tmp_path / "run" / "checkpoint", 100, ["f"], RunClock([0.0]), run_dir=tmp_path / "run"
    )
    (tmp_path / "run").mkdir()
    monkeypatch.setattr(interrupts, "requested", lambda: True)
    monkeypatch.setattr(interrupts, "take", lambda: "SIGTERM")
    with pytest.raises(
        interrupts.Interrupted, match=r"interrupted \(SIGTERM\) after episode 0; checkpoint saved"
    ):
        run_loop(trainer, [InterruptHook(checkpoint)])
    assert (tmp_path / "run" / "checkpoint").is_dir() and (tmp_path / "run" / "metrics.csv").is_file()
    assert trainer.runs[0].env_steps == 0  # before the first step: nothing half-done
    with pytest.raises(interrupts.Interrupted, match=r"^interrupted \(SIGTERM\)$"):
        run_loop(trainer, [InterruptHook(None)])


def test_the_clock_stops_for_a_finished_run(monkeypatch):
    import types

    import agents.runs.hooks as hooks

    now = [10.0]
    monkeypatch.setattr(hooks, "time", types.SimpleNamespace(perf_counter=lambda: now[0]))
    clock = RunClock([5.0, 0.0])
    now[0] = 12.0
    assert clock.walls() == [7.0, 2.0]

    class Result:
        run = 0

    clock.on_run_end(None, Result())
    now[0] = 20.0
    assert clock.walls() == [7.0, 10.0]
