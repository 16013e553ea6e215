"""sim.env.MazeEnv: every rule of the step and every reward term (docs/algorithm.md, sections 1 and 2)."""

from __future__ import annotations

import math
import random
import warnings

import gymnasium as gym
import numpy as np
import pytest

from sim.constants import DELTAS, Action
from sim.env import LOCAL_WINDOW, MazeEnv, RewardConfig, local_observation_size
from sim.generate import generate_maze
from sim.maze import Maze

N, NE, E, SE, S, SW, W, NW = (int(a) for a in Action)
INFO_KEYS = {"reason", "blocked", "steps", "visited", "astar_action", "reward_terms", "action_mask"}

WORKED = ["S...", ".#..", "...O", "...G"]


@pytest.fixture(scope="module")
def worked(make_maze) -> Maze:
    """The design contract's worked reward example; the obstacle at (2, 3) is static."""
    return make_maze(WORKED, motion="static")


def run(env: MazeEnv, actions, seed: int = 0):
    """Reset and play ``actions``; return the list of (reward, terminated, truncated, info)."""
    env.reset(seed=seed)
    out = []
    for action in actions:
        _, reward, terminated, truncated, info = env.step(action)
        out.append((reward, terminated, truncated, info))
    return out


# ---------------------------------------------------------------------------- the worked example
def test_worked_example_shaped(worked):
    env = MazeEnv(worked)
    steps = run(env, [E, W, S, S, SE, E, E])
    assert [r for r, *_ in steps] == [-15, -25, -15, -15, -15, -15, 100]
    assert steps[0][3]["reward_terms"] == {"move": -5, "closer": 10, "near_obstacle": -20}
    assert steps[1][3]["reward_terms"] == {"move": -5, "revisit": -20}
    assert [t for _, t, _, _ in steps] == [False] * 6 + [True]
    assert steps[-1][3]["reason"] == "goal" and steps[-1][3]["reward_terms"] == {"goal": 100}
    assert env.agent == (3, 3) and not any(tr for _, _, tr, _ in steps)


def test_worked_example_standard(worked):
    steps = run(MazeEnv(worked, reward="standard"), [E, W, S, S, SE, E, E])
    assert [r for r, *_ in steps] == [-1] * 6 + [100]
    assert all(info["reward_terms"] == {"step": -1} for *_, info in steps[:-1])


@pytest.mark.parametrize("reward", ["shaped", "standard"])
def test_worked_example_corner_collision(worked, reward):
    env = MazeEnv(worked, reward=reward, blocked_move="collide")
    _, (r, terminated, truncated, info) = run(env, [E, SE])
    assert r == -100 and terminated and not truncated and info["blocked"]
    assert info["reason"] == "corner" and info["reward_terms"] == {"collision": -100}
    assert env.agent == (0, 1), "a collision does not move the agent"


def test_worked_example_blocked_moves_stay(worked):
    """The worked reward example under ``stay`` (the default): a corner-blocked SE from (0,1) costs -25,
    a second one -45 (revisit n = 1, then 2); N from the start (outside the grid) costs -25."""
    env = MazeEnv(worked)
    steps = run(env, [E, SE, SE])
    assert [r for r, *_ in steps] == [-15, -25, -45]
    assert [info["blocked"] for *_, info in steps] == [False, True, True]
    assert steps[1][3]["reward_terms"] == {"move": -5, "revisit": -20}
    assert steps[2][3]["reward_terms"] == {"move": -5, "revisit": -40}
    assert not any(t or tr for _, t, tr, _ in steps) and env.agent == (0, 1)
    assert env.visit_counts[(0, 1)] == 3 and steps[-1][3]["visited"] == 2, (
        "a blocked move visits its own cell again"
    )
    ((r, terminated, _, info),) = run(MazeEnv(worked), [N])
    assert (r, terminated, info["blocked"], info["reason"]) == (-25, False, True, None)
    standard = run(MazeEnv(worked, reward="standard"), [E, SE, SE, N])
    assert [r for r, *_ in standard] == [-1, -1, -1, -1]


def test_custom_reward_config(worked):
    cfg = RewardConfig(
        collision=-7, goal=9, move=-1, closer=2, obstacle_penalty=-3, revisit=-4, standard_step=-0.5
    )
    steps = run(MazeEnv(worked, reward_config=cfg), [E, W, S, S, SE, E, E])
    assert [r for r, *_ in steps] == [-2, -5, -2, -2, -2, -2, 9]
    assert run(MazeEnv(worked, reward_config=cfg, blocked_move="collide"), [N])[0][0] == -7
    assert run(MazeEnv(worked, reward_config=cfg), [N])[0][0] == -5, "stay: move -1, revisit -4"
    assert [r for r, *_ in run(MazeEnv(worked, reward="standard", reward_config=cfg), [E, E])] == [-0.5, -0.5]
    assert MazeEnv(worked, reward_config=cfg).rewards.revisit == -4


# ---------------------------------------------------------------------------- rule 1-2: blocked moves
@pytest.mark.parametrize("reward", ["shaped", "standard"])
@pytest.mark.parametrize("action", [N, NE, W, SW, NW])
def test_leaving_the_grid_is_a_wall_collision(worked, reward, action):
    env = MazeEnv(worked, reward=reward, blocked_move="collide")
    ((r, terminated, truncated, info),) = run(env, [action])
    assert (r, terminated, truncated, info["reason"]) == (-100, True, False, "wall")
    assert info["reward_terms"] == {"collision": -100} and env.agent == (0, 0)


@pytest.mark.parametrize("action", [N, NE, W, SW, NW])
def test_leaving_the_grid_stays(worked, action):
    env = MazeEnv(worked)
    ((r, terminated, truncated, info),) = run(env, [action])
    assert (r, terminated, truncated, info["reason"], info["blocked"]) == (-25, False, False, None, True)
    assert env.agent == (0, 0) and info["steps"] == 1


def test_entering_a_wall(make_maze):
    env = MazeEnv(make_maze(["S#..", "....", "...G"]), blocked_move="collide")
    ((r, terminated, _, info),) = run(env, [E])
    assert (r, terminated, info["reason"], env.agent) == (-100, True, "wall", (0, 0))
    # a diagonal into a wall is a wall collision (rule 2 before rule 3), even with a blocked corner
    ((_, _, _, info),) = run(MazeEnv(make_maze(["S#..", ".#..", "...G"]), blocked_move="collide"), [SE])
    assert info["reason"] == "wall"
    ((r, terminated, _, info),) = run(MazeEnv(make_maze(["S#..", "....", "...G"])), [E])
    assert (r, terminated, info["blocked"], env.agent) == (-25, False, True, (0, 0))


def test_bottom_and_right_edges(make_maze):
    maze = make_maze(["G..", "...", "..S"])
    for action in (E, SE, S, SW, NE):
        ((_, _, _, info),) = run(MazeEnv(maze, blocked_move="collide"), [action])
        assert info["reason"] == "wall", Action(action).name
        ((_, _, _, info),) = run(MazeEnv(maze), [action])
        assert info["blocked"] and info["reason"] is None, Action(action).name


# ---------------------------------------------------------------------------- rule 3: corners
def test_corner_rule_walls_either_side(make_maze):
    # from (1,1): NE passes (0,1) [wall] and (1,2) [free]; SW passes (2,1) [free] and (1,0) [wall]
    env = MazeEnv(make_maze([".#.", "#S.", "..G"]), blocked_move="collide")
    for action in (NE, SW, NW):
        ((r, _, _, info),) = run(env, [action])
        assert info["reason"] in ("corner", "wall") and r == -100
    assert run(env, [NE])[0][3]["reason"] == "corner"
    assert run(env, [SW])[0][3]["reason"] == "corner"
    assert run(env, [NW])[0][3]["reason"] == "corner"  # (0,1) and (1,0) both walls, (0,0) free
    ((r, terminated, _, info),) = run(env, [SE])  # both corner cells free: allowed
    assert (info["reason"], env.agent) == ("goal", (2, 2))


def test_corner_rule_dynamic_obstacles(make_maze):
    # an obstacle on either orthogonal cell of a diagonal blocks it, as a wall does
    env = MazeEnv(make_maze(["SO..", "....", "...G"], motion="static"), blocked_move="collide")
    ((r, terminated, _, info),) = run(env, [SE])
    assert (r, terminated, info["reason"], env.agent) == (-100, True, "corner", (0, 0))
    env = MazeEnv(make_maze(["S...", "O...", "...G"], motion="static"), blocked_move="collide")
    assert run(env, [SE])[0][3]["reason"] == "corner"
    env = MazeEnv(make_maze(["S...", "O...", "...G"], motion="static"))
    ((_, terminated, _, info),) = run(env, [SE])
    assert info["blocked"] and not terminated and env.agent == (0, 0)


@pytest.mark.parametrize(
    "reward, penalty, terms", [("shaped", -25, {"move": -5, "revisit": -20}), ("standard", -1, {"step": -1})]
)
def test_corner_rule_stay(worked, reward, penalty, terms):
    env = MazeEnv(worked, reward=reward)
    steps = run(env, [E, SE])
    r, terminated, truncated, info = steps[1]
    assert (r, terminated, truncated, info["reason"]) == (penalty, False, False, None)
    assert info["reward_terms"] == terms and info["steps"] == 2
    assert env.agent == (0, 1) and env.visit_counts[(0, 1)] == 2, "staying is one more visit"


def test_corner_rule_stay_lets_obstacles_move(make_maze):
    # patrol (1,2) -> (2,2) and back; from (0,0) SE is blocked by the wall at (1,0)
    maze = make_maze(
        ["S...", "#.O.", "....", "...G"],
        obstacles=[{"cell": [1, 2], "motion": "patrol", "waypoints": [[2, 2]]}],
    )
    env = MazeEnv(maze)
    ((_, terminated, _, info),) = run(env, [SE])
    assert not terminated and env.agent == (0, 0) and env.obstacle_cells == [(2, 2)]


def test_action_mask_is_the_static_move_rule(worked):
    """``info["action_mask"]`` (reset and step): 1 exactly where the static maze lets the move go."""
    env = MazeEnv(worked)
    _, info = env.reset(seed=0)
    assert info["action_mask"].dtype == np.int8 and info["action_mask"].tolist() == [0, 0, 1, 0, 1, 0, 0, 0]
    *_, info = env.step(E)  # (0,1): SE blocked by the wall at (1,1), S into the wall
    assert info["action_mask"].tolist() == [0, 0, 1, 0, 0, 0, 1, 0]
    for action in range(8):
        probe = MazeEnv(worked)
        probe.reset(seed=0)
        probe.step(E)
        *_, step_info = probe.step(action)
        assert step_info["blocked"] == (info["action_mask"][action] == 0), Action(action).name


# ---------------------------------------------------------------------------- rule 4: into an obstacle
@pytest.mark.parametrize("reward", ["shaped", "standard"])
def test_moving_into_an_obstacle(make_maze, reward):
    env = MazeEnv(make_maze(["S...", ".O..", "...G"], motion="static"), reward=reward)
    ((r, terminated, truncated, info),) = run(env, [SE])
    assert (r, terminated, truncated, info["reason"]) == (-100, True, False, "dynamic")
    assert info["reward_terms"] == {"collision": -100} and env.agent == (0, 0)


# ---------------------------------------------------------------------------- rule 5: goal
def test_goal_ends_before_obstacles_move(make_maze):
    # a patrol between (1,2) and the goal (0,2): it would step onto the goal as the agent arrives
    maze = make_maze(
        ["S.G", "..O", "..."], obstacles=[{"cell": [1, 2], "motion": "patrol", "waypoints": [[0, 2]]}]
    )
    env = MazeEnv(maze)
    steps = run(env, [S, NE])
    assert env.obstacle_cells == [(1, 2)] and env.agent == (0, 1)
    _, r, terminated, truncated, info = env.step(E)
    assert (r, terminated, truncated, info["reason"]) == (100, True, False, "goal")
    assert env.obstacle_cells == [(1, 2)], "obstacles do not move on the goal step"
    assert info["astar_action"] is None and all(not t for _, t, _, _ in steps)


# ---------------------------------------------------------------------------- rule 6: obstacles move
def test_patrol_obstacle_entering_the_agent_cell(make_maze):
    maze = make_maze(
        ["S...", "....", "..O.", "...G"],
        obstacles=[{"cell": [2, 2], "motion": "patrol", "waypoints": [[0, 2]]}],
    )
    env = MazeEnv(maze)
    ((r1, t1, _, _), (r2, t2, tr2, info)) = run(env, [E, E])
    assert not t1 and env.obstacle_cells == [(0, 2)] and env.agent == (0, 2)
    assert (r2, t2, tr2, info["reason"]) == (-100, True, False, "dynamic")
    assert info["reward_terms"] == {"collision": -100}


def test_random_walk_obstacle_entering_the_agent_cell(make_maze):
    # the obstacle at (2,0) has exactly one legal move, N onto (1,0), where the agent steps
    env = MazeEnv(make_maze(["S..", ".#.", "O#G"]))
    ((r, terminated, _, info),) = run(env, [S])
    assert (r, terminated, info["reason"], env.obstacle_cells) == (-100, True, "dynamic", [(1, 0)])


def test_patrol_goes_back_and_forth_through_waypoints(make_maze):
    maze = make_maze(
        ["S.....", ".O....", "......", ".....G"],
        obstacles=[{"cell": [1, 1], "motion": "patrol", "waypoints": [[1, 3], [3, 3]]}],
    )
    env = MazeEnv(maze, max_steps=100)
    env.reset(seed=0)
    seen = []
    for i in range(12):
        env.step(E if i % 2 == 0 else W)  # the agent shuttles along row 0
        seen.append(env.obstacle_cells[0])
    route = [(1, 2), (1, 3), (2, 3), (3, 3), (2, 3), (1, 3), (1, 2), (1, 1), (1, 2), (1, 3), (2, 3), (3, 3)]
    assert seen == route


def test_static_obstacle_never_moves(make_maze):
    env = MazeEnv(make_maze(["S....", ".....", "..O..", "....G"], motion="static"))
    env.reset(seed=3)
    for i in range(20):
        env.step(E if i % 2 == 0 else W)
        assert env.obstacle_cells == [(2, 2)]


def test_random_walk_stays_put_when_boxed_in(make_maze):
    # (3,3) is walled in; its only free neighbour is the goal, which obstacles never enter
    env = MazeEnv(make_maze(["S.....", "......", "..###.", "..#OG.", "..###."]), max_steps=1000)
    env.reset(seed=0)
    for i in range(50):
        env.step(E if i % 2 == 0 else W)
        assert env.obstacle_cells == [(3, 3)]


def _legal_for_obstacle(walls, goal, blocked, a, b) -> bool:
    rows, cols = walls.shape
    dr, dc = b[0] - a[0], b[1] - a[1]
    if max(abs(dr), abs(dc)) != 1 or not (0 <= b[0] < rows and 0 <= b[1] < cols):
        return False
    if walls[b] or b == goal or b in blocked:
        return False
    return not (dr and dc and (walls[a[0] + dr, a[1]] or walls[a[0], a[1] + dc]))


def _safe_actions(env: MazeEnv) -> list[int]:
    """Actions that break none of rules 2-4 (so the step reaches rule 6)."""
    out = []
    r, c = env.agent
    for action, (dr, dc) in enumerate(DELTAS):
        t = (r + dr, c + dc)
        if not (0 <= t[0] < env.rows and 0 <= t[1] < env.cols) or env.walls[t] or t in env.obstacle_cells:
            continue
        if (
            dr
            and dc
            and (
                env.walls[t[0], c]
                or env.walls[r, t[1]]
                or (t[0], c) in env.obstacle_cells
                or (r, t[1]) in env.obstacle_cells
            )
        ):
            continue
        out.append(action)
    return out


@pytest.mark.parametrize("seed", range(4))
def test_random_walk_moves_are_legal(seed):
    maze = generate_maze(8, 8, n_dynamic=4, seed=seed)
    env = MazeEnv(maze, max_steps=60)
    rng = np.random.default_rng(seed)
    env.reset(seed=seed)
    moved = 0
    for _ in range(600):
        actions = _safe_actions(env)
        if not actions:
            env.reset()
            continue
        before = list(env.obstacle_cells)
        _, _, terminated, truncated, info = env.step(int(rng.choice(actions)))
        after = env.obstacle_cells
        if info["reason"] == "goal":
            assert after == before
        else:
            assert len(set(after)) == len(after), "obstacles never share a cell"
            for i, (a, b) in enumerate(zip(before, after)):
                blocked = set(after[:i]) | set(before[i + 1 :])  # obstacles move one after another
                options = [(a[0] + dr, a[1] + dc) for dr, dc in DELTAS]
                options = [o for o in options if _legal_for_obstacle(maze.walls, maze.goal, blocked, a, o)]
                if b == a:
                    assert not options, "stays put only when no move is valid"
                else:
                    assert b in options
                    moved += 1
        if terminated or truncated:
            env.reset()
    assert moved > 500


def test_random_walk_is_uniform_over_valid_moves(make_maze):
    env = MazeEnv(make_maze(["S......", ".......", ".......", "....O..", ".......", "......G"]))
    counts: dict = {}
    for seed in range(1600):
        env.reset(seed=seed)
        env.step(E)
        counts[env.obstacle_cells[0]] = counts.get(env.obstacle_cells[0], 0) + 1
    assert set(counts) == {(3 + dr, 4 + dc) for dr, dc in DELTAS}
    assert all(150 <= n <= 250 for n in counts.values()), counts  # 200 each expected


# ---------------------------------------------------------------------------- rule 7: step limit
def test_max_steps_truncates(worked):
    env = MazeEnv(worked, max_steps=3)
    steps = run(env, [E, W, E])
    assert [(t, tr, i["reason"]) for _, t, tr, i in steps] == [
        (False, False, None),
        (False, False, None),
        (False, True, "max_steps"),
    ]
    assert steps[-1][0] == -35 and steps[-1][3]["steps"] == 3, (
        "the last step keeps its reward (-5 +10 -20 -20)"
    )
    with pytest.raises(RuntimeError):
        env.step(E)


def test_goal_or_collision_on_the_last_step_is_not_truncation(worked):
    steps = run(MazeEnv(worked, max_steps=7), [E, W, S, S, SE, E, E])
    assert steps[-1][1:3] == (True, False) and steps[-1][3]["reason"] == "goal"
    steps = run(MazeEnv(worked, max_steps=2, blocked_move="collide"), [E, N])
    assert steps[-1][1:3] == (True, False) and steps[-1][3]["reason"] == "wall"
    steps = run(MazeEnv(worked, max_steps=2), [E, N])
    assert steps[-1][1:3] == (False, True) and steps[-1][3]["reason"] == "max_steps", (
        "a blocked last step truncates"
    )


def test_default_max_steps_is_1000(worked):
    env = MazeEnv(worked)
    assert env.max_steps == 1000
    env.reset(seed=0)
    for i in range(1000):
        _, _, terminated, truncated, info = env.step(E if i % 2 == 0 else W)
        assert not terminated
    assert truncated and info["reason"] == "max_steps" and info["steps"] == 1000


# ---------------------------------------------------------------------------- section 4 rows
@pytest.fixture(scope="module")
def open_maze(make_maze) -> Maze:
    """No obstacles; goal at (1, 1)."""
    return make_maze(["S...", ".G..", "....", "...."])


def test_move_alone_is_minus_5(make_maze):
    env = MazeEnv(make_maze(["G....", ".....", "..S.."]))
    ((r, _, _, info),) = run(env, [E])  # farther from the goal, no obstacles, a new cell
    assert r == -5 and info["reward_terms"] == {"move": -5}


def test_closer_to_goal_is_plus_10_strictly(open_maze):
    steps = run(MazeEnv(open_maze), [E, SW])
    assert steps[0][0] == 5 and steps[0][3]["reward_terms"] == {"move": -5, "closer": 10}
    # (0,1) -> (1,0): the same distance (1) to the goal at (1,1): no bonus
    assert steps[1][0] == -5 and steps[1][3]["reward_terms"] == {"move": -5}


def test_nearer_the_nearest_obstacle_is_minus_20(make_maze):
    # static obstacles at (0,0) and (0,6); goal out of the way below
    maze = make_maze(["O.S...O", ".......", ".......", "G......"], motion="static")
    steps = run(MazeEnv(maze), [E, E])
    # (0,2) -> (0,3): away from the nearest (0,0) (2 -> 3), towards (0,6): the nearest is now 3 away
    assert "near_obstacle" not in steps[0][3]["reward_terms"]
    # (0,3) -> (0,4): nearest goes from 3 to 2
    assert steps[1][3]["reward_terms"]["near_obstacle"] == -20


def test_obstacle_distance_uses_positions_before_they_move(make_maze):
    # the patrol steps (0,3) -> (0,4) as the agent steps (0,0) -> (0,1): against the old
    # position the agent came nearer (3 -> 2), against the new one it did not (3 -> 3)
    maze = make_maze(
        ["S..O..", "......", ".....G"],
        obstacles=[{"cell": [0, 3], "motion": "patrol", "waypoints": [[0, 5]]}],
    )
    env = MazeEnv(maze)
    ((_, _, _, info),) = run(env, [E])
    assert env.obstacle_cells == [(0, 4)]
    assert info["reward_terms"]["near_obstacle"] == -20


def test_no_obstacle_term_without_obstacles(open_maze):
    env = MazeEnv(open_maze)
    for _, _, _, info in run(env, [E, SW, N]):
        assert "near_obstacle" not in info["reward_terms"]


def test_revisit_penalty_grows_with_visits(make_maze):
    # shuttle between the start (0,0) and (0,1); the goal is far so the episode goes on
    env = MazeEnv(make_maze(["S...", "....", "....", "...G"]))
    steps = run(env, [E, W, E, W, E])
    revisits = [info["reward_terms"].get("revisit", 0) for *_, info in steps]
    assert revisits == [0, -20, -20, -40, -40], "the start counts once"
    assert env.visit_counts == {(0, 0): 3, (0, 1): 3}
    assert [info["visited"] for *_, info in steps] == [2, 2, 2, 2, 2]


def test_collision_and_goal_are_the_whole_reward(make_maze):
    # E is closer to the goal and a revisit would apply too, but the collision is all that counts
    env = MazeEnv(make_maze(["S.#G", "....", "...."]), blocked_move="collide")
    ((r, _, _, info),) = run(env, [E, W, E, E])[-1:]
    assert r == -100 and info["reward_terms"] == {"collision": -100}
    env = MazeEnv(make_maze(["SG..", "....", "...."]))
    ((r, _, _, info),) = run(env, [S, NE])[-1:]
    assert r == 100 and info["reward_terms"] == {"goal": 100}


@pytest.mark.parametrize("reward", ["shaped", "standard"])
def test_reward_is_the_sum_of_its_terms(reward):
    maze = generate_maze(10, 10, n_dynamic=2, seed=4)
    env = MazeEnv(maze, reward=reward, max_steps=40)
    rng = np.random.default_rng(0)
    env.reset(seed=0)
    for _ in range(500):
        _, r, terminated, truncated, info = env.step(int(rng.integers(8)))
        assert r == pytest.approx(sum(info["reward_terms"].values()))
        if reward == "standard":
            assert r in (-1, -100, 100)
        if terminated or truncated:
            env.reset()


# ---------------------------------------------------------------------------- info
def test_info_keys(worked):
    env = MazeEnv(worked)
    _, info = env.reset(seed=0)
    assert INFO_KEYS <= set(info)
    assert (
        info["reason"] is None and info["steps"] == 0 and info["visited"] == 1 and info["reward_terms"] == {}
    )
    assert info["astar_action"] == env.guidance.action((0, 0))
    for i, action in enumerate([S, S, SE, E, E], start=1):
        _, _, _, _, info = env.step(action)
        assert INFO_KEYS <= set(info) and info["steps"] == i
        assert info["astar_action"] == env.guidance.action(env.agent)
    assert info["reason"] == "goal" and info["astar_action"] is None and info["visited"] == 6
    assert env.last_reason == "goal"


def test_astar_action_is_the_static_plan(make_maze):
    env = MazeEnv(make_maze(["S...", ".#..", "....", "...G"]))
    _, info = env.reset(seed=0)
    # following astar_action reaches the goal along the guidance table's shortest static path
    path = [env.agent]
    while info["astar_action"] is not None:
        _, _, terminated, _, info = env.step(info["astar_action"])
        path.append(env.agent)
    assert path == env.guidance.path((0, 0)) and info["reason"] == "goal"


def test_state_exists_before_reset(worked):
    env = MazeEnv(worked)
    assert env.agent == (0, 0) and env.obstacle_cells == [(2, 3)] and env.visit_counts == {(0, 0): 1}
    with pytest.raises(RuntimeError):
        env.step(E)  # reset first


def test_constructor_rejects_bad_options(worked):
    for kwargs in (
        {"reward": "sparse"},
        {"obs": "pixels"},
        {"blocked_move": "slide"},
        {"max_steps": 0},
        {"max_steps": 2.5},
    ):
        with pytest.raises(ValueError):
            MazeEnv(worked, **kwargs)
    env = MazeEnv(worked)
    env.reset(seed=0)
    with pytest.raises(ValueError):
        env.step(8)


def test_reset_can_switch_maze(worked, make_maze):
    env = MazeEnv(worked, obs="local")
    other = make_maze(["G.....", "......", ".....S"])
    obs, _ = env.reset(seed=0, options={"maze": other})
    assert env.maze is other and env.agent == (2, 5) and env.observation_space.contains(obs)
    assert run(env, [E])[0][3]["blocked"]  # the episode runs on the new maze: (2,5) is on its edge


# ---------------------------------------------------------------------------- observations
def test_position_observation(make_maze):
    env = MazeEnv(make_maze(["S....", ".....", "....G"]))
    obs, _ = env.reset(seed=0)
    assert obs.dtype == np.float32 and obs.shape == (2,) and obs.tolist() == [0.0, 0.0]
    obs, *_ = env.step(SE)
    assert obs.tolist() == pytest.approx([1 / 2, 1 / 4])
    assert env.observation_space.contains(obs)


def _split_local(obs: np.ndarray):
    n = LOCAL_WINDOW * LOCAL_WINDOW
    return (
        obs[:2],
        obs[2],
        obs[3 : 3 + n].reshape(LOCAL_WINDOW, LOCAL_WINDOW),
        obs[3 + n : 3 + 2 * n].reshape(LOCAL_WINDOW, LOCAL_WINDOW),
    )


def test_local_observation_content(make_maze):
    maze = make_maze(["S.#...", "..O...", "#.....", "......", ".....G"], motion="static")
    env = MazeEnv(maze, obs="local")
    obs, _ = env.reset(seed=0)
    assert obs.shape == (local_observation_size(),) and obs.dtype == np.float32
    assert env.observation_space.contains(obs)
    direction, dist, walls, obstacles = _split_local(obs)
    # goal direction (unit vector, rows then cols) and distance scaled by the grid diagonal
    assert direction.tolist() == pytest.approx([4 / math.hypot(4, 5), 5 / math.hypot(4, 5)])
    assert dist == pytest.approx(math.hypot(4, 5) / math.hypot(4, 5))
    # the walls window is centred on the agent; cells outside the grid count as walls
    expected = np.array(
        [
            [1, 1, 1, 1, 1],
            [1, 1, 1, 1, 1],
            [1, 1, 0, 0, 1],  # (0,0) agent, (0,1), (0,2) wall
            [1, 1, 0, 0, 0],
            [1, 1, 1, 0, 0],  # (2,0) wall
        ]
    )
    assert walls.tolist() == expected.tolist()
    # the obstacle at (1,2) is (+1, +2) from the agent
    assert obstacles.sum() == 1 and obstacles[3, 4] == 1
    env.step(S)
    obs, *_ = env.step(E)  # agent (1,1)
    direction, dist, walls, obstacles = _split_local(obs)
    assert obstacles[2, 3] == 1 and obstacles.sum() == 1
    assert (
        walls[1, 0] == 1 and walls[0, :].tolist() == [1, 1, 1, 1, 1] and walls[1, 3] == 1 and walls[3, 1] == 1
    )
    assert walls[2, 2] == 0
    assert dist == pytest.approx(math.hypot(3, 4) / math.hypot(4, 5))


def test_local_observation_hides_far_obstacles(make_maze):
    env = MazeEnv(make_maze(["S.....", "......", "......", "......", "...O.G"], motion="static"), obs="local")
    obs, _ = env.reset(seed=0)
    assert _split_local(obs)[3].sum() == 0


def test_local_observation_at_goal(make_maze):
    env = MazeEnv(make_maze(["SG.", "...", "..."]), obs="local")
    env.reset(seed=0)
    obs, _, terminated, _, _ = env.step(E)
    direction, dist, *_ = _split_local(obs)
    assert terminated and direction.tolist() == [0, 0] and dist == 0


# ---------------------------------------------------------------------------- Gymnasium API
COMBOS = [(obs, reward) for obs in ("position", "local", "onehot") for reward in ("shaped", "standard")]


@pytest.mark.parametrize("obs, reward", COMBOS)
def test_gymnasium_env_checker(obs, reward):
    from gymnasium.utils.env_checker import check_env

    maze = generate_maze(10, 10, n_dynamic=3, seed=11)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warnings.filterwarnings("ignore", message=".*alternative render modes.*")
        check_env(MazeEnv(maze, obs=obs, reward=reward))
        check_env(gym.make("DDQNAMaze-v0", maze=maze, obs=obs, reward=reward).unwrapped)


@pytest.mark.parametrize("obs, reward", COMBOS)
def test_stable_baselines3_env_checker(obs, reward):
    from stable_baselines3.common.env_checker import check_env

    maze = generate_maze(10, 10, n_dynamic=3, seed=11)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(MazeEnv(maze, obs=obs, reward=reward), warn=True)


def test_gym_make(worked):
    env = gym.make("DDQNAMaze-v0", maze=worked, reward="standard", obs="local", max_steps=5)
    assert isinstance(env.unwrapped, MazeEnv) and env.unwrapped.max_steps == 5
    obs, info = env.reset(seed=0)
    assert env.observation_space.contains(obs) and INFO_KEYS <= set(info)
    _, r, terminated, truncated, info = env.step(E)
    assert (r, terminated, truncated) == (-1, False, False)
    env.close()


def _trajectory(env: MazeEnv, seed: int, actions) -> list:
    out = []
    obs, _ = env.reset(seed=seed)
    out.append(obs.tolist())
    for action in actions:
        obs, r, terminated, truncated, info = env.step(action)
        out.append(
            (obs.tolist(), r, terminated, truncated, info["reason"], list(env.obstacle_cells), env.agent)
        )
        if terminated or truncated:
            obs, _ = env.reset()  # no seed: continues the env's own random stream
            out.append(obs.tolist())
    return out


def test_same_seed_same_trajectory():
    maze = generate_maze(12, 12, n_dynamic=3, seed=21)
    actions = [int(a) for a in np.random.default_rng(5).integers(8, size=600)]
    a = _trajectory(MazeEnv(maze, obs="local", max_steps=50), 123, actions)
    # the global random state must not matter: obstacle motion uses the env's np_random only
    np.random.seed(99)
    random.seed(99)
    b = _trajectory(MazeEnv(maze, obs="local", max_steps=50), 123, actions)
    assert a == b
    c = _trajectory(MazeEnv(maze, obs="local", max_steps=50), 124, actions)
    assert a != c, "another seed moves the obstacles differently"


def test_reset_with_seed_repeats_within_one_env():
    maze = generate_maze(10, 10, n_dynamic=2, seed=8)
    env = MazeEnv(maze)
    actions = [E, W] * 10
    first = _trajectory(env, 7, actions)
    _trajectory(env, 8, actions)
    assert _trajectory(env, 7, actions) == first


def test_local_observation_visits_window(make_maze):
    """The third 5x5 window holds this episode's visit counts / 3 (capped at 1)."""
    env = MazeEnv(make_maze(["S.....", "......", "......", "......", ".....G"]), obs="local")
    n = LOCAL_WINDOW * LOCAL_WINDOW
    obs, _ = env.reset(seed=0)
    visits = obs[3 + 2 * n :].reshape(LOCAL_WINDOW, LOCAL_WINDOW)
    assert visits[2, 2] == pytest.approx(1 / 3) and visits.sum() == pytest.approx(1 / 3)
    env.step(E)
    obs, *_ = env.step(W)  # back on the start: visited twice; (0,1) once, now at (+0, +1)
    visits = obs[3 + 2 * n :].reshape(LOCAL_WINDOW, LOCAL_WINDOW)
    assert visits[2, 2] == pytest.approx(2 / 3) and visits[2, 3] == pytest.approx(1 / 3)
    for _ in range(3):
        env.step(E)
        obs, *_ = env.step(W)
    visits = obs[3 + 2 * n :].reshape(LOCAL_WINDOW, LOCAL_WINDOW)
    assert visits[2, 2] == 1.0  # capped


@pytest.mark.parametrize("obs", ["position", "local"])
def test_action_mask_matches_the_move_rule_on_random_mazes(obs):
    """``info["action_mask"]`` flags exactly the moves that are blocked by the static maze
    (edge, wall, corner rule against walls): each is tried on a copy of the env."""
    import copy

    rng = np.random.default_rng(7)
    checked = 0
    for seed in range(10):
        maze = generate_maze(8, 8, n_dynamic=0, seed=seed)
        env = MazeEnv(maze, obs=obs)
        _, info = env.reset(seed=seed)
        for _ in range(30):
            mask = info["action_mask"]
            for action in range(8):
                _, _, _, _, probe = copy.deepcopy(env).step(action)
                assert probe["blocked"] == (mask[action] == 0), (seed, env.agent, action)
                checked += 1
            _, _, terminated, truncated, info = env.step(int(rng.choice(np.flatnonzero(mask))))
            if terminated or truncated:
                _, info = env.reset()
    assert checked > 1000


def test_local_view_sets_the_window_size(make_maze):
    maze = make_maze(["S.#...", "..O...", "#.....", "......", ".....G"], motion="static")
    env = MazeEnv(maze, obs="local", local_view=9)
    obs, _ = env.reset(seed=0)
    assert obs.shape == (local_observation_size(9),) == (3 + 3 * 81,) and env.observation_space.contains(obs)
    walls = obs[3 : 3 + 81].reshape(9, 9)
    # rows above and columns left of the grid are walls; (0,2) is a wall 2 cells east; (2,0) 2 south
    assert (
        walls[:4].all() and walls[:, :4].all() and walls[4, 6] == 1 and walls[6, 4] == 1 and walls[4, 4] == 0
    )
    # the 5x5 centre of a 9x9 window is the default 5x5 window
    small = MazeEnv(maze, obs="local").reset(seed=0)[0]
    assert walls[2:7, 2:7].ravel().tolist() == small[3:28].tolist()
    for bad in (4, 1, 23, "5", True):
        with pytest.raises(ValueError, match="local_view"):
            MazeEnv(maze, obs="local", local_view=bad)


def test_obstacle_reach_marks_where_each_obstacle_may_move_next(make_maze):
    """``obstacle_reach``: the obstacles' window holds 1.0 on an obstacle and 0.5 on every cell
    it may enter next; over a long walk each obstacle's next cell was always one of them."""
    maze = make_maze(
        ["S.....", "..O...", "......", "...#..", "....O.", ".....G"],
        obstacles=[{"cell": [4, 4], "motion": "patrol", "waypoints": [[4, 1]]}],
    )
    view = 11  # an 11x11 window sees all of a 6x6 maze from any cell
    env = MazeEnv(maze, obs="local", local_view=view, obstacle_reach=True)
    obs, _ = env.reset(seed=4)
    n, half = view * view, view // 2
    rng = np.random.default_rng(0)
    steps = 0
    while steps < 200:
        window = obs[3 + n : 3 + 2 * n].reshape(view, view)
        r, c = env.agent
        marked = {(wr + r - half, wc + c - half) for wr, wc in zip(*np.nonzero(window == 0.5))}
        on = {(wr + r - half, wc + c - half) for wr, wc in zip(*np.nonzero(window == 1.0))}
        assert on == set(env.obstacle_cells)
        assert marked == set(env.obstacle_next_cells()) - on
        assert len(env.obstacle_next_cells()) >= 2  # the walk's neighbours and the patrol's next cell
        # without the setting the observation is the same vector without the 0.5 marks
        env.obstacle_reach = False
        np.testing.assert_array_equal(env.observation_at(env.agent), np.where(obs == 0.5, 0.0, obs))
        env.obstacle_reach = True
        reach = set(env.obstacle_next_cells())
        obs, _, terminated, truncated, _ = env.step(int(rng.integers(8)))
        steps += 1
        if terminated or truncated:
            obs, _ = env.reset()
            continue
        assert set(env.obstacle_cells) <= reach
    for bad_obs in ("position", "onehot"):
        with pytest.raises(ValueError, match="obstacle_reach"):
            MazeEnv(maze, obs=bad_obs, obstacle_reach=True)


def test_mask_obstacles_rules_out_moves_onto_an_obstacle_or_into_its_reach(make_maze):
    """``mask_obstacles``: the move mask drops a move onto an obstacle and into a cell it may
    enter next; a cell whose every move is dangerous keeps the static mask (the agent must move)."""
    from sim.moves import move_target

    maze = make_maze(["S....", ".....", "..O..", ".....", "....G"])
    env = MazeEnv(maze, mask_obstacles=True)
    plain = MazeEnv(maze)
    _, info = env.reset(seed=0)
    plain.reset(seed=0)
    static = plain.action_mask()
    danger = {(2, 2), *env.obstacle_next_cells()}
    assert (1, 1) in danger and info["action_mask"].tolist() == [
        int(static[a] and move_target((0, 0), a) not in danger) for a in range(8)
    ]
    assert info["action_mask"].sum() == static.sum() - 1  # only the diagonal into (1, 1) is dropped
    # a cell whose every move is onto an obstacle: the static mask
    boxed = MazeEnv(make_maze(["SO.", "OO.", "..G"], motion="static"), mask_obstacles=True)
    boxed.reset(seed=0)
    assert boxed.action_mask().tolist() == MazeEnv(boxed.maze).action_mask().tolist()
    # an episode walked under the mask is never hit while any safe move was left
    env = MazeEnv(generate_maze(10, 10, n_dynamic=3, seed=5), mask_obstacles=True, max_steps=300)
    rng = np.random.default_rng(1)
    _, info = env.reset(seed=2)
    hits = safe_steps = 0
    for _ in range(3000):
        danger = set(env.obstacle_cells).union(env.obstacle_next_cells())
        mask = info["action_mask"]
        action = int(rng.choice(np.flatnonzero(mask)))
        had_safe = move_target(env.agent, action) not in danger
        _, _, terminated, truncated, info = env.step(action)
        safe_steps += had_safe
        hits += had_safe and info["reason"] == "dynamic"
        if terminated or truncated:
            _, info = env.reset()
    assert safe_steps > 2000 and hits == 0


def test_env_checker_with_a_wide_local_view():
    from gymnasium.utils.env_checker import check_env

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warnings.filterwarnings("ignore", message=".*alternative render modes.*")
        check_env(MazeEnv(generate_maze(10, 10, n_dynamic=2, seed=3), obs="local", local_view=11))


def test_progress_reward_pays_the_distance_gained(make_maze):
    """``progress_reward``: the closer term is 10 x the distance gained, negative when the
    move goes away, so every path's closer terms add up to 10 x (start distance - end
    distance); with the fixed +10 a staircase earns more than the diagonal it replaces."""
    maze = make_maze(["S....", ".....", ".....", ".....", "....G"])
    potential = RewardConfig(progress_reward=True)
    diagonal, staircase = [SE] * 4, [E, S] * 4
    start = math.hypot(4, 4)

    def closer_total(actions, cfg):
        return sum(
            info["reward_terms"].get("closer", 0.0)
            for _, _, _, info in run(MazeEnv(maze, reward_config=cfg), actions)[:-1]
        )

    # the last move reaches the goal (its reward is +100 alone), so compare up to the cell before
    before_goal = math.hypot(1, 1), math.hypot(0, 1)
    assert closer_total(diagonal, potential) == pytest.approx(10 * (start - before_goal[0]))
    assert closer_total(staircase, potential) == pytest.approx(10 * (start - before_goal[1]))
    assert closer_total(staircase, RewardConfig()) > closer_total(
        diagonal, RewardConfig()
    )  # the paper's rewards the detour
    ((r, _, _, info),) = run(MazeEnv(make_maze(["G....", ".....", "..S.."]), reward_config=potential), [E])
    away = math.hypot(2, 2) - math.hypot(2, 3)
    assert info["reward_terms"]["closer"] == pytest.approx(10 * away) and r == pytest.approx(-5 + 10 * away)


def test_onehot_observation_marks_exactly_the_agents_cell(worked):
    """``onehot`` (beyond the paper): rows x cols floats, a single 1 at the agent's cell, so
    neighbouring cells share no input (docs/results/blocked-move-diagnosis.md)."""
    env = MazeEnv(worked, obs="onehot")
    obs, _ = env.reset(seed=0)
    assert obs.shape == (16,) and obs.sum() == 1.0 and obs[0] == 1.0
    obs, *_ = env.step(E)
    assert obs[1] == 1.0 and obs.sum() == 1.0
    assert np.array_equal(env.observation_at((3, 2)), np.eye(16, dtype=np.float32)[3 * 4 + 2])
