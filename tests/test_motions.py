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
