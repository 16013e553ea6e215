"""Test-only planners: astar-static, astar-replan, dstar-lite, and the planner test command's core."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from agents.baselines.planners import (
    PLANNERS,
    AStarReplanPolicy,
    AStarStaticPolicy,
    DStarLite,
    DStarLitePolicy,
    PlannerError,
    blocked_grid,
    make_planner,
    obstacle_next_cells,
)
from agents.runs.evaluate import SUMMARY_KEYS, evaluate, run_planner_test
from sim.astar import astar, path_cost
from sim.env import MazeEnv
from sim.generate import generate_maze
from sim.maze import Maze, MazeError

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "saves" / "mazes" / "paper"


def corridor(obstacle_col: int | None, motion: str = "static") -> Maze:
    grid = [list(r) for r in (".......", "S......", ".......")]
    grid[1][6] = "G"
    if obstacle_col is not None:
        grid[1][obstacle_col] = "O"
    text = "format: ddqna-maze/1\nname: corridor\ngrid:\n" + "".join(f'  - "{"".join(r)}"\n' for r in grid)
    if obstacle_col is not None:
        text += f"dynamic_obstacles:\n  - cell: [1, {obstacle_col}]\n    motion: {motion}\n"
    return Maze.from_text(text)


def off_path_maze() -> Maze:
    text = """\
format: ddqna-maze/1
name: off-path
grid:
  - "O......"
  - "S.....G"
  - "......."
dynamic_obstacles:
  - cell: [0, 0]
    motion: static
"""
    return Maze.from_text(text)


def test_registry_and_errors():
    assert {"astar-static", "astar-replan", "dstar-lite"} <= set(PLANNERS)
    maze = off_path_maze()
    assert isinstance(make_planner("astar-static", maze), AStarStaticPolicy)
    assert isinstance(make_planner("astar-replan", maze), AStarReplanPolicy)
    assert isinstance(make_planner("dstar-lite", maze), DStarLitePolicy)
    with pytest.raises(PlannerError, match="astar-static"):
        make_planner("nope", maze)


@pytest.mark.parametrize("name", ["astar-static", "astar-replan", "dstar-lite"])
def test_static_obstacle_off_path_all_reach_goal_on_shortest_path(name):
    maze = off_path_maze()
    s = evaluate(make_planner(name, maze), maze, episodes=5, seed=0, algo=name).summary
    assert s["goal_rate"] == 1.0
    assert s["path_ratio_mean"] == 1.0
    assert s["steps_mean"] == s["shortest_path_steps"] == 6


def test_astar_static_collides_with_static_obstacle_on_its_path():
    maze = corridor(3)
    s = evaluate(AStarStaticPolicy(maze), maze, episodes=5, seed=0, algo="astar-static").summary
    assert s["goal_rate"] == 0.0
    assert s["end_reasons"]["dynamic"] == 5
    assert s["path_ratio_mean"] is None
    assert s["steps_mean"] == 3  # hits it on the third move


@pytest.mark.parametrize("name", ["astar-replan", "dstar-lite"])
def test_replanners_go_around_a_static_obstacle(name):
    maze = corridor(3)
    result = evaluate(make_planner(name, maze), maze, episodes=3, seed=0, algo=name)
    s = result.summary
    assert s["goal_rate"] == 1.0
    path = [tuple(p) for p in result.episodes[0]["path"]]
    assert (1, 3) not in path
    # around through row 0 or 2: still 6 moves (two diagonals replace two straight moves)
    assert s["steps_mean"] == 6 and s["path_ratio_mean"] == 1.0


def test_replanner_detours_when_blocked_wall_to_wall():
    # the obstacle closes the middle row; the only way round is longer
    text = """\
format: ddqna-maze/1
name: detour
grid:
  - "......."
  - ".#####."
  - "S..O..G"
  - ".#####."
  - "......."
dynamic_obstacles:
  - cell: [2, 3]
    motion: static
"""
    maze = Maze.from_text(text)
    static = evaluate(AStarStaticPolicy(maze), maze, episodes=1, seed=0, algo="s").summary
    assert static["end_reasons"]["dynamic"] == 1
    for name in ("astar-replan", "dstar-lite"):
        s = evaluate(make_planner(name, maze), maze, episodes=1, seed=0, algo=name).summary
        assert s["goal_rate"] == 1.0
        assert s["path_ratio_mean"] > 1.0


def test_obstacle_next_cells():
    maze = corridor(3, motion="random_walk")
    env = MazeEnv(maze)
    env.reset(seed=0)
    nxt = obstacle_next_cells(env)
    assert nxt == {(r, c) for r in (0, 1, 2) for c in (2, 3, 4)} - {(1, 3)}
    blocked = blocked_grid(env)
    assert blocked[1, 3] and blocked[0, 2] and not blocked[env.agent]
    static_env = MazeEnv(corridor(3))
    static_env.reset(seed=0)
    assert obstacle_next_cells(static_env) == set()
    # the goal is never a next cell (reaching it ends the episode before obstacles move)
    near_goal = corridor(5, motion="random_walk")
    env = MazeEnv(near_goal)
    env.reset(seed=0)
    assert near_goal.goal not in obstacle_next_cells(env)


def test_obstacle_next_cells_patrol():
    text = """\
format: ddqna-maze/1
name: patrol
grid:
  - "......."
  - "S..O..G"
  - "......."
dynamic_obstacles:
  - cell: [1, 3]
    motion: patrol
    waypoints: [[0, 3], [2, 3]]
"""
    env = MazeEnv(Maze.from_text(text))
    env.reset(seed=0)
    # the env's own rule: the patrol's next route cell only, not the one it came from
    assert obstacle_next_cells(env) == {(0, 3)}
    for step in range(12):  # the prediction is exactly where the patrol goes
        predicted = obstacle_next_cells(env)
        _, _, term, trunc, _ = env.step(2 if step % 2 == 0 else 6)  # E / W near the start: safe
        assert not (term or trunc)
        assert predicted == {env.obstacle_cells[0]}


def test_replanner_predicts_every_real_obstacle_move():
    maze = Maze.load(PAPER / "env-08.yaml")
    env = MazeEnv(maze)
    policy = AStarReplanPolicy(maze)
    env.reset(seed=3)
    policy.reset(env)
    for _ in range(300):
        before = obstacle_next_cells(env) | set(env.obstacle_cells)
        action = policy.act(None, env)
        _, _, term, trunc, _ = env.step(action)
        if term or trunc:
            env.reset()
            policy.reset(env)
            continue
        assert set(env.obstacle_cells) <= before


@pytest.mark.slow
def test_replan_beats_static_on_paper_mazes():
    static_rates, replan_rates = [], []
    for i in range(1, 9):
        maze = Maze.load(PAPER / f"env-0{i}.yaml")
        static_rates.append(
            evaluate(AStarStaticPolicy(maze), maze, episodes=50, seed=0, algo="s").summary["goal_rate"]
        )
        replan = evaluate(AStarReplanPolicy(maze), maze, episodes=50, seed=0, algo="r").summary
        replan_rates.append(replan["goal_rate"])
        assert replan["goal_rate"] >= static_rates[-1] - 0.02
        assert replan["end_reasons"]["wall"] == replan["end_reasons"]["corner"] == 0
    assert np.mean(replan_rates) >= 0.95
    assert np.mean(replan_rates) > np.mean(static_rates)


def test_planners_are_deterministic():
    maze = Maze.load(PAPER / "env-05.yaml")
    for name in PLANNERS:
        a = evaluate(make_planner(name, maze), maze, episodes=10, seed=4, algo=name)
        b = evaluate(make_planner(name, maze), maze, episodes=10, seed=4, algo=name)
        assert [e["path"] for e in a.episodes] == [e["path"] for e in b.episodes]


# ---------------------------------------------------------------------------- D* Lite
def static_mazes():
    mazes = [
        Maze(
            Maze.load(PAPER / f"env-0{i}.yaml").walls,
            Maze.load(PAPER / f"env-0{i}.yaml").start,
            Maze.load(PAPER / f"env-0{i}.yaml").goal,
        )
        for i in range(1, 9)
    ]
    for seed in range(12):
        m = generate_maze(12, 15, n_dynamic=0, seed=seed, density=0.3)
        mazes.append(m)
    return mazes


def test_dstar_lite_matches_astar_cost_on_static_mazes():
    for maze in static_mazes():
        expected = astar(maze.walls, maze.start, maze.goal)
        planner = DStarLite(maze.walls, maze.start, maze.goal)
        assert planner.cost_to_goal() == pytest.approx(path_cost(expected), abs=1e-9)
        path = planner.path()
        assert path[0] == maze.start and path[-1] == maze.goal
        assert path_cost(path) == pytest.approx(path_cost(expected), abs=1e-9)
        # the policy walks a shortest path too
        s = evaluate(DStarLitePolicy(maze), maze, episodes=1, seed=0, algo="d").summary
        assert s["goal_rate"] == 1.0 and s["path_ratio_mean"] == 1.0


def test_dstar_lite_incremental_repairs_match_fresh_astar():
    rng = np.random.default_rng(0)
    for seed in range(6):
        maze = generate_maze(10, 10, n_dynamic=0, seed=100 + seed)
        walls = maze.walls
        planner = DStarLite(walls, maze.start, maze.goal)
        start = maze.start
        for _ in range(25):
            blocked = walls.copy()
            free = np.argwhere(~walls)
            for r, c in free[rng.choice(len(free), size=6, replace=False)]:
                blocked[r, c] = True
            blocked[start] = False
            blocked[maze.goal] = False
            planner.update(start, blocked)
            fresh = astar(blocked, start, maze.goal)
            if fresh is None:
                assert planner.cost_to_goal() == math.inf
                assert planner.next_action() is None
                continue
            assert planner.cost_to_goal() == pytest.approx(path_cost(fresh), abs=1e-9)
            path = planner.path()
            assert path_cost(path) == pytest.approx(path_cost(fresh), abs=1e-9)
            if len(path) > 1:
                start = path[1]  # move one step along the repaired plan
            if start == maze.goal:
                break


def test_dstar_lite_repairs_less_than_it_searched():
    maze = generate_maze(30, 30, n_dynamic=0, seed=5, density=0.2)
    planner = DStarLite(maze.walls, maze.start, maze.goal)
    first = planner.expansions
    path = planner.path()
    blocked = maze.walls.copy()
    blocked[path[len(path) // 2]] = True  # block one cell on the plan
    planner.update(path[1], blocked)
    assert planner.expansions - first < first
    assert planner.cost_to_goal() == pytest.approx(path_cost(astar(blocked, path[1], maze.goal)), abs=1e-9)


# ---------------------------------------------------------------------------- run_planner_test
def test_run_planner_test_writes_test_json(tmp_path):
    out = tmp_path / "astar"
    summary = run_planner_test("astar-static", PAPER / "env-02.yaml", 10, 0, out)
    assert tuple(summary) == SUMMARY_KEYS
    assert summary["algo"] == "astar-static" and summary["maze"] == "env-02" and summary["episodes"] == 10
    assert json.loads((out / "test.json").read_text()) == summary
    episodes = json.loads((out / "test_episodes.json").read_text())["episodes"]
    assert len(episodes) == 10 and episodes[0]["path"][0] == list(Maze.load(PAPER / "env-02.yaml").start)


def test_run_planner_test_errors(tmp_path):
    with pytest.raises(PlannerError):
        run_planner_test("bogus", PAPER / "env-02.yaml", 10, 0, tmp_path / "x")
    with pytest.raises(MazeError):
        run_planner_test("astar-static", tmp_path / "missing.yaml", 10, 0, tmp_path / "x")
    with pytest.raises(PlannerError):
        run_planner_test("astar-static", PAPER / "env-02.yaml", 0, 0, tmp_path / "x")
    assert not (tmp_path / "x").exists()
