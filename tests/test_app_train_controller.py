"""``TrainController``: the train scene's run without pygame (stepping, speed, evaluation, saving)."""

from __future__ import annotations

import subprocess
import sys

import pytest

from agents.learning.config import AgentConfig
from sim.maze import Maze

from conftest import ROOT

ENV01 = ROOT / "saves" / "mazes" / "paper" / "env-01.yaml"
SMALL = {"hidden": 16, "batch_size": 8, "learning_starts": 16}


def controller(episodes: int = 2000, **kwargs):
    """A controller on env-01 with a small network."""
    from app.scenes.train.controller import TrainController

    return TrainController(
        Maze.load(ENV01), config=AgentConfig.for_algo("ddqna", episodes=episodes, **SMALL), **kwargs
    )


def test_the_controller_needs_no_pygame():
    code = "import sys; import app.scenes.train.controller; assert 'pygame' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], cwd=ROOT, check=True)


def test_a_set_speed_steps_by_simulated_time():
    from app.scenes.train.controller import SPEEDS

    c = controller()
    c.set_speed(SPEEDS.index(10))
    c.playing = True
    for _ in range(60):  # one simulated second at 60 frames a second
        c.update(1 / 60)
    assert 9 <= c.run.env_steps <= 11


def test_at_max_speed_a_frame_trains_flat_out_for_most_of_the_time():
    import time

    from app.scenes.train.controller import MAX_SPEED_FPS, MAX_SPEED_SHARE, SPEEDS

    c = controller()
    c.set_speed(SPEEDS.index(None))
    c.playing = True
    c._other_s = 0.012  # drawing the last frames took 12 ms each
    start = time.perf_counter()
    c.update(1 / 60)
    spent = time.perf_counter() - start
    # ... so this frame steps for MAX_SPEED_SHARE of the frame (9 x the drawing: 108 ms), not the
    # 10 ms of a 60 Hz frame's share that halved the training
    assert spent >= 0.012 * MAX_SPEED_SHARE / (1 - MAX_SPEED_SHARE) - 0.002 > 1 / MAX_SPEED_FPS
    assert c.run.env_steps > 0
    c._other_s, c._update_end = 0.001, None  # quick frames: no more than 30 a second
    start = time.perf_counter()
    c.update(1 / 60)
    assert time.perf_counter() - start >= 1 / MAX_SPEED_FPS - 0.001 - 0.002


def test_saving_and_unsaved_work(tmp_path):
    c = controller()
    assert not c.unsaved()  # nothing trained, nothing to lose
    c.single_step()
    assert c.unsaved()
    out = c.save_run(tmp_path)
    assert (out / "model.pt").is_file() and not c.unsaved()
    c.single_step()
    assert c.unsaved()


def test_finished_runs_refuse_steps_then_train_more():
    c = controller(episodes=2)
    while c.step_once():
        pass
    assert c.finished and not c.single_step() and not c.finish_episode() and not c.play_pause()
    c.extend(3)
    assert not c.finished and c.config.episodes == 5 and c.single_step()


def test_evaluation_rows_and_the_counters(tmp_path):
    c = controller(episodes=6, eval_every=3, eval_episodes=2)
    while c.step_once():
        pass
    c.finish_evaluation()
    assert [r["episode"] for r in c.eval_rows] == [3, 6]
    assert sum(c.sources_total.values()) == c.run.env_steps
    out = c.save_run(tmp_path)
    assert (out / "eval.csv").read_text().count("\n") == 3  # header and two rows


@pytest.mark.parametrize("obs", ["position", "local"])
def test_the_q_table_covers_every_free_cell(obs):
    import numpy as np

    from app.scenes.train.controller import TrainController

    c = TrainController(
        Maze.load(ENV01), config=AgentConfig.for_algo("ddqna", obs=obs, action_mask=True, **SMALL)
    )
    values, greedy, every = c.q_table()
    walls = c.maze.walls
    assert (
        np.isnan(values[walls]).all()
        and np.isfinite(values[~walls]).all()
        and every.shape == (*walls.shape, 8)
    )
    mask = c.run.env.action_mask(c.maze.start).astype(bool)
    assert mask[greedy[c.maze.start]]  # a masked agent's greedy move is an allowed one


ENV02 = ROOT / "saves" / "mazes" / "paper" / "env-02.yaml"
PAINTED = ROOT / "saves" / "mazes" / "classroom" / "painted-corridor.yaml"


def _saved_run(tmp_path, obs: str = "onehot"):
    """A few episodes on env-01, saved as the app saves them: (folder, its weights)."""
    from app.scenes.train.controller import TrainController

    c = TrainController(
        Maze.load(ENV01), config=AgentConfig.for_algo("ddqna", episodes=3, max_steps=30, obs=obs, **SMALL)
    )
    while c.step_once():
        pass
    return c.save_run(tmp_path / "runs"), c.trainer.weights(0)


def test_a_maze_trains_after_a_saved_run_with_its_weights_and_settings(tmp_path):
    import torch
    import yaml

    from app.scenes.train.controller import TrainController

    folder, weights = _saved_run(tmp_path)
    c = TrainController(Maze.load(ENV02), config=AgentConfig.for_algo("ddqna", episodes=7, **SMALL))
    c.start_after(folder)
    start = c.trainer.weights(0)
    assert all(torch.equal(start[name], weights[name]) for name in weights)  # the saved run's network
    assert c.config == AgentConfig.for_algo("ddqna", episodes=7, max_steps=30, obs="onehot", **SMALL)
    assert c.run.epsilon == c.config.epsilon_start and c.run.episode == 0  # ε afresh, a new run
    c.single_step()
    out = c.save_run(tmp_path / "after")
    assert yaml.safe_load((out / "run.yaml").read_text())["started_from"] == folder.name
    c.restart(config=c.config)  # a fresh start forgets it
    assert c.run.started_from is None


def test_a_run_that_does_not_fit_is_refused_in_one_line_and_the_training_stays(tmp_path):
    import yaml

    from agents.errors import AgentError
    from app.scenes.train.controller import TrainController

    folder, _ = _saved_run(tmp_path)
    c = TrainController(Maze.load(PAINTED), config=AgentConfig.for_algo("ddqna", episodes=7, **SMALL))
    before = c.trainer
    with pytest.raises(AgentError, match="does not fit"):  # onehot over 10x10 cells on a 12x12 maze
        c.start_after(folder)
    assert c.trainer is before
    data = yaml.safe_load((folder / "run.yaml").read_text())
    data["config"]["algo"] = data["algo"] = "ppo"
    (folder / "run.yaml").write_text(yaml.safe_dump(data))
    with pytest.raises(AgentError, match="is a ppo run"):
        c.start_after(folder)
    assert c.trainer is before
