"""The test-episode evaluator: summary keys and values, seeding, paths, and test.json files."""

from __future__ import annotations

import json
import math

import pytest

from agents.runs.evaluate import (
    SUMMARY_KEYS,
    Policy,
    evaluate,
    read_test_episodes,
    shortest_path_steps,
    write_test_json,
)
from sim.astar import astar
from sim.constants import Action
from sim.env import REASONS, MazeEnv
from sim.maze import Maze

WORKED = """\
format: ddqna-maze/1
name: worked
grid:
  - "S..."
  - ".#.."
  - "...O"
  - "...G"
dynamic_obstacles:
  - cell: [2, 3]
    motion: static
"""

OPEN_RANDOM = """\
format: ddqna-maze/1
name: open-random
grid:
  - "S......"
  - "......."
  - "...O..."
  - "......."
  - "......G"
"""


class Scripted:
    """Plays a fixed action list every episode."""

    def __init__(self, actions):
        self.actions = list(actions)
        self.resets = 0

    def reset(self, env):
        self.i = 0
        self.resets += 1

    def act(self, obs, env):
        action = self.actions[self.i % len(self.actions)]
        self.i += 1
        return int(action)


class FollowGuidance:
    def reset(self, env):
        pass

    def act(self, obs, env):
        return env.guidance.action(env.agent)


WORKED_ACTIONS = [Action.E, Action.W, Action.S, Action.S, Action.SE, Action.E, Action.E]


def no_seconds(episodes):
    return [{k: v for k, v in e.items() if k != "seconds"} for e in episodes]


def test_scripted_policy_satisfies_protocol():
    assert isinstance(Scripted([0]), Policy)


def test_worked_example_summary_shaped_and_standard():
    maze = Maze.from_text(WORKED)
    shaped = evaluate(Scripted(WORKED_ACTIONS), maze, episodes=3, seed=0, algo="scripted")
    s = shaped.summary
    assert tuple(s) == SUMMARY_KEYS
    assert s["algo"] == "scripted" and s["maze"] == "worked" and s["episodes"] == 3 and s["seed"] == 0
    assert s["end_reasons"] == {"goal": 3, "wall": 0, "corner": 0, "dynamic": 0, "max_steps": 0}
    assert list(s["end_reasons"]) == list(REASONS)
    assert s["goal_rate"] == 1.0
    assert s["steps_mean"] == 7 and s["steps_sd"] == 0.0
    # the worked reward example: -15 -25 -15 -15 -15 -15 +100
    assert s["reward_mean"] == pytest.approx(0.0)
    # 7 distinct cells of 16
    assert s["visited_pct_mean"] == pytest.approx(7 / 16 * 100)
    shortest = len(astar(maze.walls, maze.start, maze.goal)) - 1
    assert s["shortest_path_steps"] == shortest == shortest_path_steps(maze)
    assert s["path_ratio_mean"] == pytest.approx(7 / shortest)
    # the summary's time is the mean of the episodes' own (each timed, so above zero)
    assert all(r["seconds"] > 0 for r in shaped.episodes)
    assert s["seconds_mean"] == pytest.approx(sum(r["seconds"] for r in shaped.episodes) / 3)

    standard = evaluate(
        Scripted(WORKED_ACTIONS), maze, episodes=1, seed=0, algo="scripted", reward="standard"
    )
    assert standard.summary["reward_mean"] == pytest.approx(-6 + 100)
    assert standard.summary["steps_sd"] == 0.0


def test_episode_records_and_paths():
    maze = Maze.from_text(WORKED)
    result = evaluate(Scripted(WORKED_ACTIONS), maze, episodes=2, seed=0, algo="scripted")
    assert len(result.episodes) == 2
    ep = result.episodes[0]
    assert tuple(ep) == (
        "episode",
        "steps",
        "reward",
        "reason",
        "visited_pct",
        "seconds",
        "path",
        "obstacle_paths",
    )
    assert ep["episode"] == 1 and result.episodes[1]["episode"] == 2
    assert ep["steps"] == 7 and ep["reason"] == "goal" and ep["reward"] == pytest.approx(0.0)
    assert ep["path"] == [[0, 0], [0, 1], [0, 0], [1, 0], [2, 0], [3, 1], [3, 2], [3, 3]]
    assert ep["obstacle_paths"] == [[[2, 3]] * 8]  # static obstacle, one entry per time step
    assert ep["visited_pct"] == pytest.approx(7 / 16 * 100)
    bare = evaluate(Scripted(WORKED_ACTIONS), maze, episodes=1, seed=0, algo="x", record_paths=False)
    assert bare.episodes[0]["path"] is None and bare.episodes[0]["obstacle_paths"] is None


def test_collisions_no_goal_and_max_steps():
    maze = Maze.from_text(WORKED)
    # under blocked_move: collide, N from the top-left start leaves the grid
    walls = evaluate(Scripted([Action.N]), maze, episodes=4, seed=1, algo="x", blocked_move="collide")
    s = walls.summary
    assert s["end_reasons"]["wall"] == 4 and s["goal_rate"] == 0.0
    assert s["path_ratio_mean"] is None
    assert s["reward_mean"] == -100.0 and s["steps_mean"] == 1.0
    # SE from (0,1) is a corner collision: (1,1) is a wall
    corner = evaluate(
        Scripted([Action.E, Action.SE]), maze, episodes=1, seed=1, algo="x", blocked_move="collide"
    )
    assert corner.summary["end_reasons"]["corner"] == 1
    # oscillate E/W until the step limit
    looping = evaluate(Scripted([Action.E, Action.W]), maze, episodes=2, seed=1, algo="x", max_steps=10)
    s = looping.summary
    assert s["end_reasons"]["max_steps"] == 2 and s["steps_mean"] == 10
    assert s["visited_pct_mean"] == pytest.approx(2 / 16 * 100)


def test_seeding_matches_manual_loop_and_is_deterministic():
    maze = Maze.from_text(OPEN_RANDOM)
    policy = FollowGuidance()
    a = evaluate(policy, maze, episodes=15, seed=7, algo="g")
    b = evaluate(policy, maze, episodes=15, seed=7, algo="g")
    assert no_seconds(a.episodes) == no_seconds(b.episodes)
    assert {k: v for k, v in a.summary.items() if k != "seconds_mean"} == {
        k: v for k, v in b.summary.items() if k != "seconds_mean"
    }
    # contract: reset(seed=seed) for the first episode, then reset() without a seed
    env = MazeEnv(maze)
    trails = []
    for i in range(15):
        env.reset(seed=7 if i == 0 else None)
        trail = [list(env.obstacle_cells[0])]
        while True:
            _, _, term, trunc, _ = env.step(env.guidance.action(env.agent))
            trail.append(list(env.obstacle_cells[0]))
            if term or trunc:
                break
        trails.append(trail)
    assert [e["obstacle_paths"][0] for e in a.episodes] == trails
    other = evaluate(policy, maze, episodes=15, seed=8, algo="g")
    assert [e["obstacle_paths"] for e in other.episodes] != [e["obstacle_paths"] for e in a.episodes]


def test_steps_sd_is_sample_sd():
    maze = Maze.from_text(WORKED)

    class Alternating(Scripted):
        def reset(self, env):
            super().reset(env)
            # odd episodes: 1 step (wall), even: 7 steps (goal)
            self.actions = [Action.N] if self.resets % 2 else WORKED_ACTIONS

    s = evaluate(Alternating([0]), maze, episodes=4, seed=0, algo="x", blocked_move="collide").summary
    assert s["steps_mean"] == 4.0
    assert s["steps_sd"] == pytest.approx(math.sqrt(4 * 9 / 3))
    assert s["goal_rate"] == 0.5
    assert s["path_ratio_mean"] == pytest.approx(7 / s["shortest_path_steps"])


def test_bad_episode_count():
    maze = Maze.from_text(WORKED)
    with pytest.raises(ValueError):
        evaluate(Scripted([0]), maze, episodes=0, seed=0, algo="x")


def test_write_test_json_is_atomic_and_complete(tmp_path):
    maze = Maze.from_text(WORKED)
    result = evaluate(Scripted(WORKED_ACTIONS), maze, episodes=3, seed=5, algo="scripted")
    run = tmp_path / "run"
    path = write_test_json(run, result.summary, result.episodes)
    assert path == run / "test.json"
    loaded = json.loads(path.read_text())
    assert loaded == result.summary
    assert list(loaded) == list(SUMMARY_KEYS)
    assert read_test_episodes(run) == result.episodes
    assert sorted(p.name for p in run.iterdir()) == ["test.json", "test_episodes.json"]  # no temp files left
    # overwrite with a no-goal summary: None survives as JSON null
    bad = evaluate(Scripted([Action.N]), maze, episodes=1, seed=0, algo="x")
    write_test_json(run, bad.summary)
    assert json.loads((run / "test.json").read_text())["path_ratio_mean"] is None
