"""Maze families: spec parsing, multi-maze training, family tests."""

from __future__ import annotations

import json

import pytest
from test_cli_agents import assert_one_line_error, main_py

from agents.errors import AgentError
from agents.learning.config import AgentConfig
from agents.learning.trainer import Trainer
from sim.families import parse_family
from sim.maze import MazeError


def test_random_spec_is_deterministic_and_disjoint_by_seed():
    a = parse_family("random:10x10:density=0.2:dynamic=1:count=5:seed=0")
    b = parse_family("random:10x10:count=5:seed=0")
    c = parse_family("random:10x10:count=5:seed=5")
    assert a == b and len(a) == 5
    assert not {m.name for m in a} & {m.name for m in c}
    assert all(m.shape == (10, 10) and len(m.obstacles) == 1 for m in a)


def test_folder_spec(tmp_path):
    for m in parse_family("random:8x9:count=3:seed=1"):
        m.save(tmp_path / f"{m.name}.yaml")
    mazes = parse_family(str(tmp_path))
    assert [m.shape for m in mazes] == [(8, 9)] * 3


def test_a_range_of_obstacle_counts_takes_each_count_in_turn():
    mazes = parse_family("random:15x15:density=0.2:dynamic=1-3:count=7:seed=300000")
    assert [len(m.obstacles) for m in mazes] == [1, 2, 3, 1, 2, 3, 1]
    # the same seeds with one count give the same walls: the range changes only the obstacles
    one = parse_family("random:15x15:density=0.2:dynamic=1:count=7:seed=300000")
    assert mazes[0] == one[0] and all((a.walls == b.walls).all() for a, b in zip(mazes, one))


def test_specs_joined_by_plus_are_one_family_of_all_their_mazes():
    mazes = parse_family("random:10x10:count=2:seed=7+random:12x14:dynamic=2:count=3:seed=9")
    assert [m.shape for m in mazes] == [(10, 10)] * 2 + [(12, 14)] * 3
    assert [m.name for m in mazes][2] == "random-12x14-s9"
    with pytest.raises(MazeError, match="count"):
        parse_family("random:10x10:count=2+random:10x10:count=0")


def test_a_folder_whose_name_has_a_plus_is_still_a_folder(tmp_path):
    folder = tmp_path / "mazes+more"
    folder.mkdir()
    for maze in parse_family("random:8x9:count=2:seed=3"):
        maze.save(folder / f"{maze.name}.yaml")
    assert [m.shape for m in parse_family(str(folder))] == [(8, 9)] * 2


@pytest.mark.parametrize(
    "spec, fragment",
    [
        ("random:10:count=3", "ROWSxCOLS"),
        ("random:10x10:colour=red", "unknown"),
        ("random:10x10:count=x", "count"),
        ("random:10x10:count=0", "count"),
        ("random:100x100", "between"),
        ("/no/such/folder", "neither"),
        ("random:10x10:dynamic=x", "a count K or a range A-B"),
        ("random:10x10:dynamic=3-1", "first count"),
    ],
)
def test_bad_specs(spec, fragment):
    with pytest.raises(MazeError, match=fragment):
        parse_family(spec)


def test_each_episode_draws_a_maze_from_the_family():
    family = parse_family("random:10x10:count=20:seed=0")
    cfg = AgentConfig.for_algo("ddqna", obs="local", episodes=40, hidden=16, batch_size=8, learning_starts=8)
    trainer = Trainer([family[0]], [cfg], [0], families=[family])
    trainer.run_to_end()
    names = [h["maze"] for h in trainer.runs[0].history]
    assert len(set(names)) > 10 and set(names) <= {m.name for m in family}
    with pytest.raises(AgentError, match="local"):
        Trainer([family[0]], [cfg.replace(obs="position")], [0], families=[family])


def test_train_and_test_on_a_family(tmp_path):
    out = tmp_path / "fam"
    proc = main_py(
        "train",
        "--mazes",
        "random:10x10:count=30:seed=0",
        "--episodes",
        "30",
        "--out",
        str(out),
        "--quiet",
        "--set",
        "hidden=16",
        "--set",
        "batch_size=8",
        "--set",
        "learning_starts=8",
    )
    assert proc.returncode == 0, proc.stderr
    proc = main_py("test", str(out), "--mazes", "random:10x10:count=4:seed=100000", "--episodes", "2")
    assert proc.returncode == 0, proc.stderr
    summary = json.loads((out / "test.json").read_text())
    assert summary["episodes"] == 8 and len(summary["per_maze"]) == 4
    assert {m["maze"] for m in summary["per_maze"]} == {f"random-10x10-s{100000 + i}" for i in range(4)}
    proc = main_py(
        "test",
        "astar-static",
        "--mazes",
        "random:10x10:count=4:seed=100000",
        "--episodes",
        "2",
        "--out",
        str(tmp_path / "p"),
    )
    assert proc.returncode == 0, proc.stderr
    planner = json.loads((tmp_path / "p" / "test.json").read_text())
    assert planner["path_ratio_mean"] in (None, 1.0)
    if planner["path_ratio_mean"] is not None:  # the blind shortest path is never longer than itself
        assert planner["path_ratio_median"] == 1.0 and planner["path_ratio_over_2"] == 0.0
    assert_one_line_error(
        main_py("train", "--mazes", "random:10x10:count=3", "--obs", "position"), "--obs local"
    )


def test_shielded_wide_view_agent_trains_tests_and_never_hits_a_visible_wall(tmp_path):
    """``--set local_view=7 --set action_mask=true --set progress_reward=true``: the run records them, its network takes the
    wider observation, and its greedy test never ends in a wall or corner collision on mazes
    without a way to be boxed in (walls only)."""
    import yaml

    out = tmp_path / "shielded"
    proc = main_py(
        "train",
        "--mazes",
        "random:10x10:count=20:seed=0",
        "--episodes",
        "20",
        "--out",
        str(out),
        "--quiet",
        "--set",
        "hidden=16",
        "--set",
        "batch_size=8",
        "--set",
        "learning_starts=8",
        "--set",
        "local_view=7",
        "--set",
        "action_mask=true",
        "--set",
        "progress_reward=true",
        "--set",
        "blocked_move=collide",
    )
    assert proc.returncode == 0, proc.stderr
    config = yaml.safe_load((out / "run.yaml").read_text())["config"]
    assert config["local_view"] == 7 and config["action_mask"] is True and config["progress_reward"] is True
    proc = main_py(
        "test", str(out), "--mazes", "random:10x10:dynamic=0:count=6:seed=100000", "--episodes", "3"
    )
    assert proc.returncode == 0, proc.stderr
    summary = json.loads((out / "test.json").read_text())
    assert summary["episodes"] == 18
    assert summary["end_reasons"]["wall"] == 0 and summary["end_reasons"]["corner"] == 0, summary[
        "end_reasons"
    ]
    # the same network unshielded does hit walls: the shield, not luck, kept it safe
    run_yaml = yaml.safe_load((out / "run.yaml").read_text())
    run_yaml["config"]["action_mask"] = False
    (out / "run.yaml").write_text(yaml.safe_dump(run_yaml))
    proc = main_py(
        "test", str(out), "--mazes", "random:10x10:dynamic=0:count=6:seed=100000", "--episodes", "3"
    )
    assert proc.returncode == 0, proc.stderr
    unshielded = json.loads((out / "test.json").read_text())["end_reasons"]
    assert unshielded["wall"] + unshielded["corner"] > 0, unshielded
