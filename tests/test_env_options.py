"""EnvOptions: one object carries a run's env settings to every env it builds, each default
written once and each check made once."""

from __future__ import annotations

import dataclasses

import pytest

from agents.learning.config import AgentConfig
from sim.env import ENV_DEFAULTS, EnvOptions, MazeEnv

from conftest import ROOT

ENV01 = ROOT / "saves" / "mazes" / "paper" / "env-01.yaml"


def test_the_settings_defaults_are_the_envs():
    cfg = AgentConfig()
    for name in ("obs", "max_steps", "blocked_move"):
        assert getattr(cfg, name) == getattr(ENV_DEFAULTS, name)
    assert AgentConfig.for_algo("ddqna").env() == dataclasses.replace(ENV_DEFAULTS)


def test_a_bad_option_is_refused_by_the_options_themselves():
    from sim.maze import Maze

    maze = Maze.load(ENV01)
    for bad, fragment in (
        ({"obs": "pixels"}, "obs must be one of"),
        ({"max_steps": 0}, r"max_steps must be an integer in \[1, 100000\]"),
        ({"obs": "position", "local_view": 7}, "local_view sets the local observation's windows"),
        ({"blocked_move": "bounce"}, "blocked_move must be"),
        ({"visit_cap": 5}, "visit_cap sets the local observation"),
    ):
        with pytest.raises(ValueError, match=fragment):
            EnvOptions(**bad)
        with pytest.raises(ValueError, match=fragment):  # the env checks nothing itself
            MazeEnv(maze, **bad)


def test_a_runs_options_reach_its_training_and_test_envs():
    from agents.learning.trainer import Trainer
    from agents.runs.evaluate import evaluate
    from sim.maze import Maze

    maze = Maze.load(ENV01)
    cfg = AgentConfig.for_algo(
        "ddqna", obs="local", visit_cap=5, max_steps=7, hidden=8, blocked_move="collide"
    )
    options = cfg.env()
    assert (options.obs, options.visit_cap, options.max_steps, options.blocked_move) == (
        "local",
        5,
        7,
        "collide",
    )
    trainer = Trainer.single(maze, cfg, seed=0)
    assert trainer.runs[0].env.options == options

    seen = []

    class Still:
        def reset(self, env):
            seen.append(env.options)

        def act(self, obs, env):
            return 0

    result = evaluate(Still(), maze, episodes=1, seed=0, algo="ddqna", options=options)
    assert seen == [options] and result.episodes[0]["steps"] <= 7


@pytest.mark.slow
def test_a_baselines_options_reach_its_envs_with_the_standard_reward():
    from agents.baselines.sb3 import make_vec_env
    from sim.maze import Maze

    maze = Maze.load(ENV01)
    vec = make_vec_env(maze, 1, options=AgentConfig.for_algo("ppo", max_steps=9).env())
    assert vec.envs[0].options == dataclasses.replace(ENV_DEFAULTS, reward="standard", max_steps=9)


def test_each_options_type_and_range_is_its_annotation():
    from sim.options import check_local_view, check_visit_cap

    for bad, message in (
        ({"reward": ["shaped"]}, "reward must be 'shaped' or 'standard', got ['shaped']"),
        ({"local_view": 4}, "local_view must be an odd integer in [3, 21], got 4"),
        ({"local_view": 5.0}, "local_view must be an odd integer in [3, 21], got 5.0"),
        ({"max_steps": True}, "max_steps must be an integer in [1, 100000], got True"),
        ({"visit_cap": 1001}, "visit_cap must be an integer in [1, 1000], got 1001"),
        ({"obstacle_reach": 1}, "obstacle_reach must be true or false, got 1"),
        # two problems: the reward's is told first, as the options are listed in EnvOptions' check
        ({"mask_obstacles": 0, "reward": "x"}, "reward must be 'shaped' or 'standard', got 'x'"),
    ):
        with pytest.raises(ValueError) as info:
            EnvOptions(**bad)
        assert str(info.value) == message
    assert check_local_view(21) == 21 and check_visit_cap(1000) == 1000
    with pytest.raises(ValueError, match=r"local_view must be an odd integer in \[3, 21\], got 23"):
        check_local_view(23)
