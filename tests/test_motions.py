"""sim.motions: every obstacle motion is one class, and the env, the planners, the observation,
the maze files, the generator and the editor all follow the registry.

The checks run over ``MOTIONS``, so a motion added there is held to them without a new test.
"""

from __future__ import annotations

import numpy as np
import pytest

from agents.baselines.planners import obstacle_next_cells
from sim.env import MazeEnv
from sim.generate import generate_maze
from sim.maze import DynamicObstacle, Maze, MazeError
from sim.motions import MOTIONS, Ground, motion_for, motion_legend, patrol_route

GRID = """\
format: ddqna-maze/1
name: motions
grid:
  - "S........."
  - "...#......"
  - "..O....O.."
  - "......#..."
  - ".O.......G"
"""


def maze_with(motion: str) -> Maze:
    """GRID with every obstacle moving by ``motion`` (a waypoint where the motion needs one)."""
    base = Maze.from_text(GRID)
    waypoints = {(2, 2): ((2, 6),), (2, 7): ((4, 7),), (4, 1): ((0, 1),)}
    obstacles = [
        DynamicObstacle(o.cell, motion, waypoints[o.cell] if MOTIONS[motion].needs_waypoints else ())
        for o in base.obstacles
    ]
    return Maze(base.walls, base.start, base.goal, obstacles, name=f"all-{motion}")


@pytest.mark.parametrize("motion", list(MOTIONS))
def test_next_cells_hold_every_real_move(motion):
    """What the observation, the move mask and the planners avoid is what the env can do."""
    maze = maze_with(motion)
    env = MazeEnv(maze, max_steps=60)
    rng = np.random.default_rng(0)
    env.reset(seed=1)
    for _ in range(300):
        before = list(env.obstacle_cells)
        predicted = [set(m.next_cells(c)) for m, c in zip(env.motions, before)]
        _, _, term, trunc, _ = env.step(int(rng.integers(8)))
        for after, cell, cells in zip(env.obstacle_cells, before, predicted):
            assert after in cells or after == cell  # an obstacle with nowhere to go stays
        assert all(m.phase_ok(m.index, m.direction) for m in env.motions)
        if term or trunc:
            env.reset()


@pytest.mark.parametrize("motion", list(MOTIONS))
def test_the_planners_read_the_envs_rule(motion):
    env = MazeEnv(maze_with(motion))
    env.reset(seed=0)
    for _ in range(5):
        assert obstacle_next_cells(env) == set(env.obstacle_next_cells()) - {env.maze.goal}
        env.step(4)


@pytest.mark.parametrize("motion", list(MOTIONS))
def test_a_motion_survives_the_file_and_a_checkpoint(motion):
    maze = maze_with(motion)
    assert Maze.from_text(maze.to_text()) == maze
    env = MazeEnv(maze, max_steps=20)
    env.reset(seed=2)
    for action in (2, 2):
        env.step(action)
    state = env.get_state()
    again = MazeEnv(maze, max_steps=20)
    again.reset(seed=9)
    again.set_state(state)
    assert again.get_state() == state
    while not env.done:  # along the free top row: both envs go on the same way
        mine, theirs = again.step(2), env.step(2)
        assert mine[1:4] == theirs[1:4] and again.obstacle_cells == env.obstacle_cells


def test_the_file_format_names_the_registry():
    with pytest.raises(MazeError, match=r"unknown motion 'teleport'; use one of " + ", ".join(MOTIONS)):
        Maze.from_text(GRID + "dynamic_obstacles:\n  - cell: [2, 2]\n    motion: teleport\n")
    with pytest.raises(
        MazeError, match=r"dynamic_obstacles\[0\]\.waypoints: a patrol needs at least one waypoint"
    ):
        Maze.from_text(GRID + "dynamic_obstacles:\n  - cell: [2, 2]\n    motion: patrol\n")


def test_the_generator_draws_each_motion_that_needs_no_waypoints():
    for name, kind in MOTIONS.items():
        if kind.needs_waypoints:
            with pytest.raises(ValueError, match="motion must be one of"):
                generate_maze(8, 8, seed=0, motion=name)
        else:
            maze = generate_maze(8, 8, seed=0, motion=name)
            assert {o.motion for o in maze.obstacles} == {name}


def test_letters_legend_and_editor_menu_cover_every_motion():
    pytest.importorskip("pygame")
    from app.scenes.editor.tools import MOTION_LABELS
    from app.ui.maze_view import MOTION_LETTERS

    letters = [kind.letter for kind in MOTIONS.values()]
    assert len(set(letters)) == len(letters) and not set(letters) & set(".#SGO")
    assert MOTION_LETTERS == {name: kind.letter for name, kind in MOTIONS.items()}
    assert list(MOTION_LABELS) == list(MOTIONS)
    for name, kind in MOTIONS.items():  # each menu entry starts like the letter on the obstacle
        assert MOTION_LABELS[name][0].upper() == kind.letter
        assert f"{kind.letter} {kind.words}" in motion_legend()


def test_patrol_routes_are_cached_and_copied():
    maze = maze_with("patrol")
    o = maze.obstacles[0]
    first = patrol_route(maze.walls, o.cell, o.waypoints)
    first.append((9, 9))  # a caller's change must not reach the cache
    assert patrol_route(maze.walls, o.cell, o.waypoints) == first[:-1]
    bound = motion_for(Ground(maze.walls, maze.goal), o)
    assert bound.route == first[:-1] and bound.next_cells(o.cell) == [first[1]]


# ---------------------------------------------------------------------------- bounce
BOUNCE = """\
format: ddqna-maze/1
name: bounce
grid:
  - "S........."
  - ".........."
  - "..O...#..."
  - ".........."
  - ".......O.G"
dynamic_obstacles:
  - cell: [2, 2]
    motion: bounce
"""


def walk(motion, cell, steps):
    """The cells ``motion`` visits from ``cell`` in ``steps`` steps (nothing else moving)."""
    out = []
    for _ in range(steps):
        assert motion.next_cells(cell) == ([] if motion._move(cell)[1] == cell else [motion._move(cell)[1]])
        cell = motion.step(cell, np.random.default_rng(0), [cell])
        out.append(cell)
    return out


def test_bounce_goes_straight_on_and_turns_back_at_a_wall_and_the_edge():
    maze = Maze.from_text(BOUNCE)
    bounce = motion_for(Ground(maze.walls, maze.goal), maze.obstacles[0])
    cells = walk(bounce, (2, 2), 10)
    assert [c for _, c in cells] == [3, 4, 5, 4, 3, 2, 1, 0, 1, 2]  # wall at column 6, edge at -1
    assert {r for r, _ in cells} == {2}


def test_bounce_heads_towards_its_waypoint_and_turns_at_the_goal():
    text = BOUNCE.replace("    motion: bounce\n", "    motion: bounce\n    waypoints: [[0, 2]]\n")
    text += "  - cell: [4, 7]\n    motion: bounce\n"
    maze = Maze.from_text(text)
    ground = Ground(maze.walls, maze.goal)
    up, east = (motion_for(ground, o) for o in maze.obstacles)
    assert walk(up, (2, 2), 6) == [(1, 2), (0, 2), (1, 2), (2, 2), (3, 2), (4, 2)]
    assert walk(east, (4, 7), 3) == [(4, 8), (4, 7), (4, 6)]  # the goal at (4, 9) is shut to it


def test_bounce_stays_when_both_ways_are_shut():
    walls = np.zeros((5, 10), dtype=bool)
    walls[2, 0] = walls[2, 2] = True  # (2, 1) is shut east and west
    maze = Maze(walls, (0, 0), (4, 9), [DynamicObstacle((2, 1), "bounce")])
    bounce = motion_for(Ground(maze.walls, maze.goal), maze.obstacles[0])
    assert walk(bounce, (2, 1), 2) == [(2, 1), (2, 1)] and bounce.next_cells((2, 1)) == []


def test_bounce_in_the_env_the_file_and_the_planners():
    maze = Maze.from_text(BOUNCE)
    assert maze.obstacles[0].motion == "bounce" and Maze.from_text(maze.to_text()) == maze
    env = MazeEnv(maze, obs="local", obstacle_reach=True)
    env.reset(seed=0)
    assert env.obstacle_next_cells()[:1] == [(2, 3)] and obstacle_next_cells(env) >= {(2, 3)}
    seen = []
    for _ in range(5):  # the agent stays on the start's row 0, the bounce on its row 2
        env.step(2 if env.agent[1] < 8 else 6)
        seen.append(env.obstacle_cells[0])
    assert seen == [(2, 3), (2, 4), (2, 5), (2, 4), (2, 3)]
    assert env.get_state()["patrol_index"][0] == 6  # heading west (DELTAS index)


def test_a_patrol_switched_to_a_bounce_stays_valid():
    # its first waypoint is its own cell (as in the classroom mazes): the next one sets the heading
    text = BOUNCE.replace(
        "    motion: bounce\n", "    motion: bounce\n    waypoints: [[2, 2], [4, 2], [0, 2]]\n"
    )
    maze = Maze.from_text(text)
    bounce = motion_for(Ground(maze.walls, maze.goal), maze.obstacles[0])
    assert walk(bounce, (2, 2), 3) == [(3, 2), (4, 2), (3, 2)]


def test_a_phase_no_motion_can_be_in_is_refused():
    ground = Ground(maze_with("patrol").walls, maze_with("patrol").goal)
    walk, patrol, bounce = (
        motion_for(ground, maze_with(m).obstacles[0]) for m in ("random_walk", "patrol", "bounce")
    )
    assert walk.phase_ok(0, 1) and not walk.phase_ok(3, 1)
    assert patrol.phase_ok(len(patrol.route) - 1, -1) and not patrol.phase_ok(len(patrol.route), 1)
    assert not patrol.phase_ok(0, 0)
    assert bounce.phase_ok(7, 1) and not bounce.phase_ok(8, 1) and not bounce.phase_ok(2, -1)
