"""sim.generate: random solvable mazes and the paper's suite of eleven environments."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sim.astar import astar
from sim.env import MazeEnv
from sim.generate import DEFAULT_DENSITY, generate_maze, paper_suite
from sim.maze import Maze

ROOT = Path(__file__).resolve().parent.parent
PAPER = ROOT / "saves" / "mazes" / "paper"

sizes = st.integers(3, 24)
seeds = st.integers(0, 2**32 - 1)
densities = st.sampled_from([0.0, 0.1, DEFAULT_DENSITY, 0.3])


def _generate_or_skip(*args, **kwargs) -> Maze | None:
    """The maze, or ``None`` when the arguments leave no room (a tiny grid, a short path)."""
    try:
        return generate_maze(*args, **kwargs)
    except ValueError:
        return None


def _chebyshev(a, b) -> int:
    return max(abs(a[0] - b[0]), abs(a[1] - b[1]))


def test_same_seed_same_maze():
    for seed in (0, 1, 12345):
        a = generate_maze(12, 15, n_dynamic=2, seed=seed)
        b = generate_maze(12, 15, n_dynamic=2, seed=seed)
        assert a == b and a.to_text() == b.to_text()
        assert a.seed == seed and a.shape == (12, 15)
    assert generate_maze(12, 15, seed=0) != generate_maze(12, 15, seed=1)


def test_generation_does_not_touch_global_random_state():
    np.random.seed(1)
    a = generate_maze(10, 10, seed=5)
    np.random.seed(2)
    assert generate_maze(10, 10, seed=5) == a


@settings(deadline=None, derandomize=True)
@given(rows=sizes, cols=sizes, density=densities, n_dynamic=st.integers(0, 3), seed=seeds)
def test_random_placement_rules(rows, cols, density, n_dynamic, seed):
    maze = _generate_or_skip(rows, cols, density=density, n_dynamic=n_dynamic, seed=seed)
    if maze is None:
        return
    assert maze.shape == (rows, cols)
    # always solvable, and a valid maze file
    assert astar(maze.walls, maze.start, maze.goal) is not None
    maze.validate()
    # start and goal at least 0.6 x the diagonal apart (Euclidean, between cell centres)
    assert math.dist(maze.start, maze.goal) >= 0.6 * math.hypot(rows - 1, cols - 1) - 1e-9
    # each obstacle on its own free cell, at Chebyshev distance >= 2 from start and goal
    cells = [o.cell for o in maze.obstacles]
    assert len(cells) == n_dynamic == len(set(cells))
    for cell in cells:
        assert not maze.walls[cell]
        assert _chebyshev(cell, maze.start) >= 2 and _chebyshev(cell, maze.goal) >= 2
    assert all(o.motion == "random_walk" for o in maze.obstacles)


def _middle_third_index(path, cell) -> float:
    """Where ``cell`` lies along ``path`` as a fraction of its moves (0 start, 1 goal)."""
    return path.index(cell) / (len(path) - 1)


@settings(deadline=None, derandomize=True)
@given(rows=sizes, cols=sizes, density=densities, n_dynamic=st.integers(1, 3), seed=seeds)
def test_on_path_placement_rules(rows, cols, density, n_dynamic, seed):
    maze = _generate_or_skip(rows, cols, density=density, n_dynamic=n_dynamic, seed=seed, placement="on_path")
    if maze is None:
        return
    path = astar(maze.walls, maze.start, maze.goal)
    assert path is not None
    assert math.dist(maze.start, maze.goal) >= 0.6 * math.hypot(rows - 1, cols - 1) - 1e-9
    cells = [o.cell for o in maze.obstacles]
    assert len(cells) == n_dynamic == len(set(cells))
    moves = len(path) - 1
    for cell in cells:
        assert cell in path and cell not in (maze.start, maze.goal)
        # on the middle third of the static shortest path (to within one cell of rounding)
        fraction = _middle_third_index(path, cell)
        assert 1 / 3 - 1 / moves - 1e-9 <= fraction <= 2 / 3 + 1 / moves + 1e-9, (path, cell)


def test_on_path_needs_room_on_the_path():
    # a 3x3 grid's longest shortest path has 3 cells: only one middle cell to put an obstacle on
    with pytest.raises(ValueError):
        generate_maze(3, 3, density=0.0, n_dynamic=2, seed=0, placement="on_path")


def test_static_motion_and_name():
    maze = generate_maze(8, 9, n_dynamic=2, seed=3, motion="static", name="fixed")
    assert maze.name == "fixed" and all(o.motion == "static" for o in maze.obstacles)
    assert generate_maze(8, 9, seed=3).name == "random-8x9-s3"


@pytest.mark.parametrize(
    "kwargs",
    [
        {"rows": 2, "cols": 10},
        {"rows": 10, "cols": 65},
        {"rows": 10, "cols": 10, "density": 1.0},
        {"rows": 10, "cols": 10, "density": -0.1},
        {"rows": 10, "cols": 10, "n_dynamic": -1},
        {"rows": 10, "cols": 10, "placement": "everywhere"},
        {"rows": 10, "cols": 10, "motion": "teleport"},
        {"rows": 10, "cols": 10, "motion": "patrol"},  # would need waypoints: could not be saved and loaded
        {"rows": 3, "cols": 3, "n_dynamic": 10},
        {"rows": 10, "cols": 10, "density": 0.95},
    ],
)
def test_bad_arguments_raise_value_error(kwargs):
    rows, cols = kwargs.pop("rows"), kwargs.pop("cols")
    with pytest.raises(ValueError):
        generate_maze(rows, cols, **kwargs)


def _blind_follower_survives(maze: Maze, seed: int) -> bool:
    """Follow the static A* guidance, blind to the obstacle; True when the goal is reached."""
    env = MazeEnv(maze, max_steps=1000)
    env.reset(seed=seed)
    while True:
        _, _, terminated, truncated, info = env.step(env.guidance.action(env.agent))
        if terminated or truncated:
            return info["reason"] == "goal"


def test_on_path_lowers_a_blind_shortest_path_followers_survival_to_about_0_38():
    """With ``on_path`` a blind agent following the shortest path survives 0.38 of the time on 10x10.

    Measured with one random-walk obstacle, 1000 mazes x 5 episodes per size: 0.38 on 10x10,
    0.41 on 12x12, 0.45 on 15x15, 0.48 on 18x18 (+-0.014); the misses are ~5:1 running into the
    obstacle vs. a diagonal whose corner cell it holds. With ``random`` placement the same agent
    survives 0.79 of the time on 10x10. This test uses a smaller sample (300 x 3) on 10x10.
    """
    on_path = [generate_maze(10, 10, n_dynamic=1, seed=s, placement="on_path") for s in range(300)]
    rate = np.mean(
        [_blind_follower_survives(m, 1000 * i + e) for i, m in enumerate(on_path) for e in range(3)]
    )
    random = [generate_maze(10, 10, n_dynamic=1, seed=s) for s in range(300)]
    random_rate = np.mean(
        [_blind_follower_survives(m, 1000 * i + e) for i, m in enumerate(random) for e in range(3)]
    )
    print(f"blind shortest-path follower survives: on_path {rate:.3f}, random {random_rate:.3f}")
    assert 0.30 <= rate <= 0.46, rate  # 0.38 +- 3 sd of a 900-episode sample
    assert random_rate > rate + 0.2


# ---------------------------------------------------------------------------- the paper's suite
EXPECTED_SUITE = [(f"env-{i:02d}", 10, 1) for i in range(1, 9)] + [
    (f"env-{i:02d}-k{k}", size, k) for i, size in ((9, 12), (10, 15), (11, 18)) for k in (1, 2, 3)
]


@pytest.fixture(scope="module")
def suite() -> list[Maze]:
    return paper_suite()


def test_paper_suite_sizes_and_obstacles(suite):
    assert len(suite) == 17
    assert [(m.name, m.rows, len(m.obstacles)) for m in suite] == EXPECTED_SUITE
    for maze in suite:
        assert maze.rows == maze.cols
        maze.validate()
        assert math.dist(maze.start, maze.goal) >= 0.6 * math.hypot(maze.rows - 1, maze.cols - 1)
        for o in maze.obstacles:
            assert o.motion == "random_walk"
            assert _chebyshev(o.cell, maze.start) >= 2 and _chebyshev(o.cell, maze.goal) >= 2


def test_paper_suite_k_variants_share_walls_start_goal(suite):
    by_name = {m.name: m for m in suite}
    for i in (9, 10, 11):
        k1, k2, k3 = (by_name[f"env-{i:02d}-k{k}"] for k in (1, 2, 3))
        for variant in (k2, k3):
            assert np.array_equal(variant.walls, k1.walls)
            assert (variant.start, variant.goal, variant.seed) == (k1.start, k1.goal, k1.seed)
        assert set(k1.obstacles) <= set(k2.obstacles) <= set(k3.obstacles)
    # the eleven environments are different mazes
    distinct = {m.walls.tobytes() + bytes(m.start) + bytes(m.goal) for m in suite}
    assert len(distinct) == 11


def test_paper_suite_is_seeded(suite):
    assert paper_suite() == suite
    other = paper_suite(seed=1)
    assert [m.name for m in other] == [m.name for m in suite]
    assert other != suite


def test_shipped_paper_mazes_equal_paper_suite(suite):
    shipped = sorted(p.stem for p in PAPER.glob("*.yaml"))
    assert shipped == sorted(name for name, _, _ in EXPECTED_SUITE)
    for maze in suite:
        assert Maze.load(PAPER / f"{maze.name}.yaml") == maze, maze.name
