"""AgentConfig: algo presets, YAML loading, unknown keys and limits rejected."""

from __future__ import annotations

import dataclasses
import inspect

import pytest

from agents.errors import AgentError
from agents.learning.config import AgentConfig, parse_overrides


def test_algos_differ_only_by_reward_and_guidance():
    a, s, d = (AgentConfig.for_algo(n).to_dict() for n in ("ddqna", "ddqn-star", "ddqn"))
    assert (a["reward"], a["guidance_p"]) == ("shaped", 0.5)
    assert (s["reward"], s["guidance_p"]) == ("shaped", 0.0)
    assert (d["reward"], d["guidance_p"]) == ("standard", 0.0)
    differing = {k for k in a if not (a[k] == s[k] == d[k])}
    assert differing == {"algo", "reward", "guidance_p"}


def test_paper_table5_defaults():
    cfg = AgentConfig()
    assert (
        cfg.episodes,
        cfg.max_steps,
        cfg.epsilon_start,
        cfg.epsilon_end,
        cfg.epsilon_decay,
        cfg.gamma,
        cfg.target_update_every,
    ) == (2000, 1000, 1.0, 0.01, 0.9977, 0.99, 10)


def test_every_field_has_a_docstring():
    source = inspect.getsource(AgentConfig)
    for f in dataclasses.fields(AgentConfig):
        line = next(i for i, text in enumerate(source.splitlines()) if text.strip().startswith(f"{f.name}:"))
        assert source.splitlines()[line + 1].strip().startswith('"""'), f.name


def test_yaml_unknown_key_rejected(tmp_path):
    path = tmp_path / "cfg.yaml"
    path.write_text("algo: ddqna\nhidden: 32\nlearning_rat: 0.1\n")
    with pytest.raises(AgentError, match="unknown setting 'learning_rat'"):
        AgentConfig.from_yaml(path)


def test_yaml_loads_and_overrides(tmp_path):
    path = tmp_path / "cfg.yaml"
    path.write_text("algo: ddqn\nhidden: 32\n")
    cfg = AgentConfig.from_yaml(path, episodes=5)
    assert (cfg.algo, cfg.reward, cfg.hidden, cfg.episodes) == ("ddqn", "standard", 32, 5)


@pytest.mark.parametrize(
    "change, fragment",
    [
        ({"replay_size": 10**9}, "replay_size"),
        ({"episodes": 0}, "episodes"),
        ({"guidance_p": 1.5}, "guidance_p"),
        ({"hidden": "wide"}, "hidden"),
        ({"reward": "nice"}, "reward"),
        ({"max_steps": 10**7}, "max_steps"),
    ],
)
def test_bad_values_rejected_with_the_limit(change, fragment):
    with pytest.raises(AgentError, match=fragment):
        AgentConfig.for_algo("ddqna", **change)


def test_parse_overrides():
    assert parse_overrides(["hidden=32", "learning_rate=0.01", "obs=local"]) == {
        "hidden": 32,
        "learning_rate": 0.01,
        "obs": "local",
    }
    with pytest.raises(AgentError):
        parse_overrides(["hidden"])


@pytest.mark.parametrize(
    "change, fragment",
    [
        ({"obs": "local", "local_view": 4}, "local_view"),
        ({"obs": "local", "local_view": 23}, "local_view"),
        ({"action_mask": "yes"}, "action_mask"),
        ({"blocked_move": "slide"}, "blocked_move"),
        (
            {"obstacle_reach": True},
            "obstacle_reach marks cells in the local observation; this run uses obs 'position'",
        ),
        ({"obs": "local", "obstacle_reach": 1}, "obstacle_reach must be true or false, got 1"),
        ({"mask_obstacles": True}, "mask_obstacles narrows the move mask; set action_mask too"),
        (
            {"obs": "local", "action_mask": True, "mask_patience": 3},
            "mask_patience loosens mask_obstacles; set mask_obstacles too",
        ),
        (
            {"visit_cap": 10},
            "visit_cap sets the local observation's visit window; this run uses obs 'position'",
        ),
        ({"obs": "local", "visit_cap": 0}, r"visit_cap must be an integer in \[1, 1000\], got 0"),
        ({"obs": "local", "visit_cap": 1001}, "visit_cap"),
    ],
)
def test_local_view_action_mask_and_blocked_move_validated(change, fragment):
    with pytest.raises(AgentError, match=fragment):
        AgentConfig.for_algo("ddqna", **change)


def test_sb3_baselines_refuse_ddqn_only_settings():
    with pytest.raises(AgentError, match="DDQN family"):
        AgentConfig.for_algo("ppo", action_mask=True)
    with pytest.raises(AgentError, match="DDQN family"):
        AgentConfig.for_algo("a2c", obs="local", local_view=7)
    assert (
        AgentConfig.for_algo("ddqna", obs="local", local_view=7, action_mask=True).env_options()["local_view"]
        == 7
    )
    assert (
        AgentConfig.for_algo("ddqna", obs="local", obstacle_reach=True).env_options()["obstacle_reach"]
        is True
    )
    assert AgentConfig.for_algo("ddqna", obs="local", visit_cap=10).env_options()["visit_cap"] == 10


def test_old_settings_names_load():
    """A ``run.yaml`` written before ``blocked_move`` and ``action_mask`` still loads: ``corner_rule``
    becomes ``blocked_move`` (``collide`` is exactly the old behaviour) and ``shield`` ``action_mask``."""
    old = AgentConfig.from_dict({"algo": "ddqna", "corner_rule": "collide", "obs": "local", "shield": True})
    assert old.blocked_move == "collide" and old.action_mask is True
    assert AgentConfig.from_dict({"algo": "ddqna"}).blocked_move == "stay"
    assert AgentConfig.for_algo("ddqna").env_options()["blocked_move"] == "stay"


def test_progress_reward_reaches_the_env_and_needs_the_shaped_reward():
    cfg = AgentConfig.for_algo("ddqna", obs="local", progress_reward=True)
    assert cfg.env_options()["reward_config"].progress_reward is True
    assert AgentConfig.for_algo("ddqna").env_options()["reward_config"].progress_reward is False
    with pytest.raises(AgentError, match="standard reward"):
        AgentConfig.for_algo("ddqn", progress_reward=True)
    with pytest.raises(AgentError, match="DDQN family"):
        AgentConfig.for_algo("ppo", progress_reward=True)


def test_obstacle_penalty_reaches_the_env():
    from sim.env import MazeEnv
    from sim.generate import generate_maze

    cfg = AgentConfig.for_algo("ddqna", obs="local", obstacle_penalty=0.0)
    env = MazeEnv(generate_maze(8, 8, seed=1), reward=cfg.reward, **cfg.env_options())
    assert (
        env.rewards.obstacle_penalty == 0.0
        and AgentConfig.for_algo("ddqna").env_options()["reward_config"].obstacle_penalty == -20.0
    )
    for bad, fragment in ((5.0, "obstacle_penalty"), ("no", "obstacle_penalty")):
        with pytest.raises(AgentError, match=fragment):
            AgentConfig.for_algo("ddqna", obstacle_penalty=bad)
    with pytest.raises(AgentError, match="standard reward"):
        AgentConfig.for_algo("ddqn", obstacle_penalty=0.0)


@pytest.mark.parametrize(
    "name, value",
    [
        ("dropout", 1.0),  # every unit dropped: 1 / (1 - p) was a ZeroDivisionError
        ("dropout", 1),
        ("dropout", -0.1),
        ("gamma", 1.5),
        ("epsilon_start", float("nan")),
        ("epsilon_end", -0.01),
        ("epsilon_decay", 1.01),
        ("guidance_decay", float("inf")),
    ],
)
def test_probability_settings_stay_in_their_range(name, value):
    with pytest.raises(AgentError, match=rf"^{name} must be a number in \[0, 1[\])], got"):
        AgentConfig.from_dict({name: value})
    assert AgentConfig.from_dict({"dropout": 0.0, "gamma": 1.0, "epsilon_decay": 1.0}).dropout == 0.0


def test_dropout_one_from_the_command_line_is_one_line(tmp_path):
    from inprocess import run_main

    proc = run_main(
        "train", "saves/mazes/paper/env-01.yaml", "--out", str(tmp_path / "r"), "--set", "dropout=1.0"
    )
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert (
        proc.stderr.strip().splitlines() == [proc.stderr.strip()]
        and "dropout must be a number in [0, 1)" in proc.stderr
    )
    assert not (tmp_path / "r").exists()


def test_a_settings_refusal_is_one_line_naming_the_field_and_what_is_allowed():
    for data, message in (
        ({"hidden": "wide"}, "hidden must be an integer in [1, 4096], got 'wide'"),
        ({"learning_rate": 0}, "learning_rate must be a number in (0, 1), got 0"),
        ({"action_mask": 1}, "action_mask must be true or false, got 1"),
        ({"guidance_planner": "astar"}, "guidance_planner must be one of static, replan, got 'astar'"),
        (
            {0: 1},
            "unknown setting 0; known settings are "
            + ", ".join(f.name for f in dataclasses.fields(AgentConfig)),
        ),
    ):
        with pytest.raises(AgentError) as caught:
            AgentConfig.from_dict(data)
        assert str(caught.value) == message
    with pytest.raises(AgentError, match=r"^run\.yaml: config: hidden must be"):
        AgentConfig.from_dict({"hidden": 0}, source="run.yaml: config")
    assert AgentConfig.from_dict({"obstacle_penalty": 0, "gamma": 1}).obstacle_penalty == 0.0
    assert type(AgentConfig.from_dict({"gamma": 1}).gamma) is float  # as run.yaml has always written it


def test_the_env_settings_are_refused_by_the_envs_options_alone():
    """AgentConfig builds its EnvOptions and passes its refusal on, word for word."""
    from sim.env import EnvOptions

    for bad in (
        {"obs": "pixels"},
        {"blocked_move": "slide"},
        {"max_steps": 0},
        {"max_steps": True},
        {"local_view": 7},
    ):
        with pytest.raises(ValueError) as env_refusal:
            EnvOptions(**bad)
        with pytest.raises(AgentError) as settings_refusal:
            AgentConfig.from_dict(bad)
        assert str(settings_refusal.value) == str(env_refusal.value)


def test_a_settings_file_names_itself_for_its_own_bad_values(tmp_path):
    path = tmp_path / "agent.yaml"
    path.write_text("hidden: 0\nlearning_rat: 0.1\n")
    with pytest.raises(AgentError, match=rf"^{path}: hidden must be an integer in \[1, 4096\], got 0$"):
        AgentConfig.from_yaml(path)
    path.write_text("hidden: 0\n")
    assert AgentConfig.from_yaml(path, hidden=8).hidden == 8  # an override replaces the file's value
    with pytest.raises(AgentError, match=r"^hidden must be"):  # the override's own value is not the file's
        AgentConfig.from_yaml(tmp_path / "agent.yaml", hidden=-1)
