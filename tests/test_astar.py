"""sim.astar: A* and the guidance table, checked against a brute-force shortest path."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from sim.astar import GuidanceTable, astar, move_allowed, octile, path_cost
from sim.constants import DELTAS, MOVE_COSTS, Action

# Written out here, independently of sim.constants: the eight moves and their costs.
EIGHT = {(-1, 0), (-1, 1), (0, 1), (1, 1), (1, 0), (1, -1), (0, -1), (-1, -1)}
SQRT2 = math.sqrt(2.0)
TOL = 1e-9
# derandomize: the same examples every run, so the suite is seeded like everything else
PROPERTY = settings(deadline=None, derandomize=True)


@st.composite
def grids(draw, max_side: int = 9) -> np.ndarray:
    rows = draw(st.integers(1, max_side))
    cols = draw(st.integers(1, max_side))
    wall_share = draw(st.sampled_from([0, 1, 2, 3]))  # of 8: 0 %, 12.5 %, 25 %, 37.5 % walls
    elements = st.sampled_from([True] * wall_share + [False] * (8 - wall_share))
    return draw(arrays(np.bool_, (rows, cols), elements=elements))


@st.composite
def grid_and_two_cells(draw):
    walls = draw(grids())
    rows, cols = walls.shape
    cell = st.tuples(st.integers(0, rows - 1), st.integers(0, cols - 1))
    return walls, draw(cell), draw(cell)


def legal(walls: np.ndarray, a, b) -> bool:
    """The corner-rule move a -> b, from first principles."""
    rows, cols = walls.shape
    dr, dc = b[0] - a[0], b[1] - a[1]
    if (dr, dc) not in EIGHT:
        return False
    if not (0 <= b[0] < rows and 0 <= b[1] < cols) or walls[b] or walls[a]:
        return False
    if dr and dc:
        return not walls[a[0] + dr, a[1]] and not walls[a[0], a[1] + dc]
    return True


def all_pairs(walls: np.ndarray) -> np.ndarray:
    """Floyd-Warshall over the 8-connected corner-rule graph: dist[i, j] between flat cells."""
    rows, cols = walls.shape
    n = rows * cols
    dist = np.full((n, n), np.inf)
    np.fill_diagonal(dist, np.where(walls.ravel(), np.inf, 0.0))
    for r in range(rows):
        for c in range(cols):
            for dr, dc in EIGHT:
                b = (r + dr, c + dc)
                if legal(walls, (r, c), b):
                    dist[r * cols + c, b[0] * cols + b[1]] = SQRT2 if dr and dc else 1.0
    for k in range(n):
        dist = np.minimum(dist, dist[:, k, None] + dist[None, k, :])
    return dist


def check_path(walls: np.ndarray, path: list, start, goal) -> float:
    """Assert ``path`` is a legal walk from start to goal; return its cost."""
    assert path[0] == tuple(start) and path[-1] == tuple(goal)
    assert len(set(path)) == len(path), "a shortest path never revisits a cell"
    cost = 0.0
    for a, b in zip(path, path[1:]):
        assert (b[0] - a[0], b[1] - a[1]) in EIGHT, "every move is one of the 8"
        assert not walls[b], "never enters a wall"
        assert legal(walls, a, b), "obeys the corner rule"
        cost += SQRT2 if a[0] != b[0] and a[1] != b[1] else 1.0
    return cost


@PROPERTY
@given(grid_and_two_cells())
def test_astar_matches_brute_force(case):
    walls, start, goal = case
    cols = walls.shape[1]
    best = all_pairs(walls)[start[0] * cols + start[1], goal[0] * cols + goal[1]]
    path = astar(walls, start, goal)
    if not np.isfinite(best):
        assert path is None, "None exactly when unreachable"
        return
    assert path is not None
    cost = check_path(walls, path, start, goal)
    assert cost == pytest.approx(best, abs=TOL)
    assert path_cost(path) == pytest.approx(cost, abs=TOL)
    assert astar(walls, start, goal) == path, "deterministic"


@PROPERTY
@given(grid_and_two_cells())
def test_guidance_table_matches_brute_force_and_astar(case):
    walls, _, goal = case
    rows, cols = walls.shape
    to_goal = all_pairs(walls)[:, goal[0] * cols + goal[1]]  # the graph is symmetric
    table = GuidanceTable(walls, goal)
    for r in range(rows):
        for c in range(cols):
            cell = (r, c)
            best = to_goal[r * cols + c]
            action = table.action(cell)
            if not np.isfinite(best):
                assert table.cost(cell) == math.inf
                assert action is None and table.path(cell) is None
                assert astar(walls, cell, goal) is None
                continue
            assert table.cost(cell) == pytest.approx(best, abs=TOL)
            assert table.cost(cell) == pytest.approx(path_cost(astar(walls, cell, goal)), abs=TOL)
            if cell == tuple(goal):
                assert action is None and table.cost(cell) == 0.0 and table.path(cell) == [cell]
                continue
            assert action in range(8) and isinstance(action, int)
            dr, dc = DELTAS[action]
            nxt = (r + dr, c + dc)
            assert legal(walls, cell, nxt)
            assert MOVE_COSTS[action] + table.cost(nxt) == pytest.approx(table.cost(cell), abs=TOL)
            path = table.path(cell)
            assert check_path(walls, path, cell, goal) == pytest.approx(best, abs=TOL)


@PROPERTY
@given(grids(max_side=6))
def test_move_allowed_is_the_corner_rule(walls):
    rows, cols = walls.shape
    for r in range(rows):
        for c in range(cols):
            if walls[r, c]:
                continue
            for action in Action:
                dr, dc = DELTAS[action]
                assert move_allowed(walls, (r, c), action) == legal(walls, (r, c), (r + dr, c + dc))


def test_actions_and_costs_are_the_design_table():
    assert [DELTAS[a] for a in Action] == [
        (-1, 0),
        (-1, 1),
        (0, 1),
        (1, 1),
        (1, 0),
        (1, -1),
        (0, -1),
        (-1, -1),
    ]
    assert [a.name for a in Action] == ["N", "NE", "E", "SE", "S", "SW", "W", "NW"]
    assert MOVE_COSTS == tuple(SQRT2 if a % 2 else 1.0 for a in range(8))


def test_empty_grid_cost_is_octile():
    walls = np.zeros((7, 9), dtype=bool)
    for goal in [(0, 0), (6, 8), (3, 4), (0, 8)]:
        table = GuidanceTable(walls, goal)
        for r in range(7):
            for c in range(9):
                assert table.cost((r, c)) == pytest.approx(octile((r, c), goal), abs=TOL)
                assert path_cost(astar(walls, (r, c), goal)) == pytest.approx(octile((r, c), goal), abs=TOL)


def test_corner_rule_forces_the_long_way():
    # S at (0,0), G at (1,1): the diagonal passes (0,1), a wall, so go S then E.
    walls = np.array([[0, 1], [0, 0]], dtype=bool)
    assert astar(walls, (0, 0), (1, 1)) == [(0, 0), (1, 0), (1, 1)]
    assert GuidanceTable(walls, (1, 1)).action((0, 0)) == Action.S
    # both corner cells walls: no way through
    walls = np.array([[0, 1], [1, 0]], dtype=bool)
    assert astar(walls, (0, 0), (1, 1)) is None


def test_start_equals_goal_and_wall_endpoints():
    walls = np.zeros((3, 3), dtype=bool)
    walls[1, 1] = True
    assert astar(walls, (0, 0), (0, 0)) == [(0, 0)]
    assert astar(walls, (1, 1), (0, 0)) is None
    assert astar(walls, (0, 0), (1, 1)) is None
    table = GuidanceTable(walls, (1, 1))
    assert table.action((0, 0)) is None and table.cost((0, 0)) == math.inf and table.path((0, 0)) is None
    table = GuidanceTable(walls, (0, 0))
    assert table.action((1, 1)) is None and table.cost((1, 1)) == math.inf


def test_astar_accepts_numpy_cells_and_int_arrays():
    walls = np.zeros((4, 4), dtype=np.int8)
    path = astar(walls, np.array([0, 0]), (np.int64(3), np.int64(3)))
    assert path == [(0, 0), (1, 1), (2, 2), (3, 3)]
    assert all(type(v) is int for cell in path for v in cell)


def test_path_cost():
    assert path_cost([(0, 0)]) == 0.0
    assert path_cost([(0, 0), (0, 1), (1, 2)]) == pytest.approx(1 + SQRT2)


def test_the_search_trace_is_the_search_that_finds_the_path():
    from sim.astar import search_trace, shortest_path
    from sim.generate import generate_maze

    for seed in range(20):
        maze = generate_maze(12, 12, n_dynamic=0, seed=seed)
        trace = search_trace(maze.walls, maze.start, maze.goal)
        assert trace.path == shortest_path(maze.walls, maze.start, maze.goal)  # the one path every view draws
        assert path_cost(trace.path) == pytest.approx(path_cost(astar(maze.walls, maze.start, maze.goal)))
        assert trace.expanded[0] == maze.start and len(set(trace.expanded)) == len(trace.expanded)
        assert maze.goal not in trace.expanded  # the search takes the goal, it does not expand it
        closed, frontier = trace.at(len(trace.expanded))
        assert maze.goal in frontier and not (closed & frontier)
        assert all(not maze.walls[cell] for cell in closed | frontier)
