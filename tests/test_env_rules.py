"""sim.env.MazeEnv: every rule of the step and every reward term (docs/algorithm.md, sections 1 and 2)."""

from __future__ import annotations

import numpy as np
import pytest

from sim.constants import DELTAS, Action
from sim.env import MazeEnv, RewardConfig
from sim.generate import generate_maze
from sim.maze import Maze

N, NE, E, SE, S, SW, W, NW = (int(a) for a in Action)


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
