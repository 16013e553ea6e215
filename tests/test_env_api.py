"""sim.env.MazeEnv as the agents and Gymnasium see it: info, observations, seeding and the API checkers."""

from __future__ import annotations

import math
import random
import warnings

import gymnasium as gym
import numpy as np
import pytest
from test_env_rules import run

from agents.learning.presets import preset_config
from sim.constants import Action
from sim.env import LOCAL_WINDOW, MazeEnv, RewardConfig, local_observation_size
from sim.generate import generate_maze

N, NE, E, SE, S, SW, W, NW = (int(a) for a in Action)
INFO_KEYS = {"reason", "blocked", "steps", "visited", "astar_action", "reward_terms", "action_mask"}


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


def test_visit_cap_keeps_the_visit_window_counting(make_maze):
    """With ``visit_cap`` 10 a cell visited 5 times shows 5 / 10, where the default cap of 3
    shows 1.0 from the third visit on; other observations refuse a changed cap."""
    maze = make_maze(["S.....", "......", "......", "......", ".....G"])
    n = LOCAL_WINDOW * LOCAL_WINDOW
    shown = {}
    for cap in (3, 10):
        env = MazeEnv(maze, obs="local", visit_cap=cap)
        env.reset(seed=0)
        for _ in range(4):  # back on the start 4 times: 5 visits
            env.step(E)
            obs, *_ = env.step(W)
        shown[cap] = obs[3 + 2 * n :].reshape(LOCAL_WINDOW, LOCAL_WINDOW)[2, 2]
    assert shown[3] == 1.0 and shown[10] == pytest.approx(0.5)
    for bad in (0, 1001, 2.5, True):
        with pytest.raises(ValueError, match="visit_cap"):
            MazeEnv(maze, obs="local", visit_cap=bad)
    with pytest.raises(ValueError, match="visit_cap"):
        MazeEnv(maze, obs="position", visit_cap=10)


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


def test_mask_patience_lets_a_pacing_agent_near_an_obstacle_again(make_maze):
    """``mask_patience``: on a cell the agent has been on that many times this episode the mask
    is the static one again (it may take the risk rather than pace); before, and with patience
    0, moves into an obstacle's reach stay ruled out."""
    maze = make_maze(["S....", ".....", "..O..", ".....", "....G"], motion="static")
    static = MazeEnv(maze).action_mask((1, 1)).tolist()
    for patience in (0, 2):
        env = MazeEnv(maze, mask_obstacles=True, mask_patience=patience)
        env.reset(seed=0)
        guarded = env.action_mask((1, 1)).tolist()
        assert guarded != static  # the diagonal onto the obstacle at (2, 2) is ruled out
        env.visit_counts[(1, 1)] = 1
        assert env.action_mask((1, 1)).tolist() == guarded  # one visit: still patient
        env.visit_counts[(1, 1)] = 2
        assert env.action_mask((1, 1)).tolist() == (static if patience else guarded)
    # walked for real: the agent's own visits release it (the start counts as its first visit)
    near = make_maze([".....", ".S...", "..O..", ".....", "....G"], motion="static")
    env = MazeEnv(near, mask_obstacles=True, mask_patience=2)
    _, info = env.reset(seed=0)
    assert info["action_mask"][3] == 0  # south-east, onto the obstacle: ruled out
    env.step(2)  # east to (1, 2)
    _, _, _, _, info = env.step(6)  # back west to the start: its second visit
    assert env.agent == (1, 1) and info["action_mask"].tolist() == MazeEnv(near).action_mask((1, 1)).tolist()
    with pytest.raises(ValueError, match=r"mask_patience must be an integer in \[0, 100000\], got -1"):
        MazeEnv(maze, mask_obstacles=True, mask_patience=-1)
    with pytest.raises(ValueError, match="mask_patience loosens mask_obstacles; set mask_obstacles too"):
        MazeEnv(maze, mask_patience=2)  # without the obstacles' mask there is nothing to let go of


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


def test_the_classroom_agent_takes_the_risk_after_pacing(make_maze):
    """The app's default agent (``--preset classroom``) reaches the env with the mask's patience,
    its ``mask_risk`` and without the term for moving towards an obstacle: on its third visit to a
    cell beside an obstacle the mask lets go of the obstacle's reach but not of its own cell, and
    a move towards the obstacle costs only the step."""
    options = preset_config("classroom").env()
    near = make_maze([".....", ".S...", "..O..", ".....", "....G"], motion="static")
    env = MazeEnv(near, options=options)
    _, info = env.reset(seed=0)
    static = MazeEnv(near).action_mask((1, 1)).tolist()
    assert info["action_mask"].tolist() != static  # first visit: kept out of the obstacle's reach
    env.step(2)  # east to (1, 2), beside the obstacle
    env.step(6)  # back west: the start's second visit
    env.step(2)
    _, _, _, _, info = env.step(6)  # the third
    onto = 3  # south-east, onto the obstacle: the shortest move, ruled out (a sure collision)
    assert env.agent == (1, 1) and info["action_mask"].tolist() == [
        int(a != onto and m) for a, m in enumerate(static)
    ]
    _, _, _, _, info = env.step(0)  # north, away from the goal, not towards the obstacle
    _, _, _, _, info = env.step(4)  # south, towards the obstacle
    assert env.agent == (1, 1) and info["reward_terms"]["near_obstacle"] == 0  # the paper's: -20
