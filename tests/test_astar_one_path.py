"""One A* path: the editor, its search animation, the train view, replay, ``plan`` and
``screenshot`` draw the same shortest path for the same maze, on mazes with several of one cost."""

from __future__ import annotations

import argparse

import numpy as np
import pytest
from test_app_scenes import game, open_scene  # noqa: F401  (fixture)

from sim.astar import GuidanceTable, astar, path_cost, search_trace, shortest_path
from sim.generate import generate_maze
from sim.maze import Maze


def two_ways() -> Maze:
    """A wall down the middle: round it left or round it right, the same cost either way."""
    walls = np.zeros((5, 5), dtype=bool)
    walls[1:4, 2] = True
    return Maze(walls, (0, 0), (4, 4), [], name="two-ways")


def ties() -> list[Maze]:
    """Mazes where the planners' ``astar`` and the guidance table pick different shortest paths."""
    mazes = [two_ways()]
    for seed in range(12):
        maze = generate_maze(12, 12, n_dynamic=1, seed=seed)
        if astar(maze.walls, maze.start, maze.goal) != shortest_path(maze.walls, maze.start, maze.goal):
            mazes.append(maze)
    assert len(mazes) >= 4
    return mazes


def test_the_one_path_is_a_shortest_path_and_the_guidance_tables():
    for maze in ties():
        path = shortest_path(maze.walls, maze.start, maze.goal)
        assert path[0] == maze.start and path[-1] == maze.goal
        cost = path_cost(path)
        assert cost == pytest.approx(path_cost(astar(maze.walls, maze.start, maze.goal)))
        assert path == GuidanceTable(maze.walls, maze.goal).path(maze.start)  # the agent's guidance
    # the lowest action index among equal moves: north round the wall first
    assert shortest_path(two_ways().walls, (0, 0), (4, 4))[:3] == [(0, 0), (0, 1), (0, 2)]


def test_the_search_animation_ends_on_the_one_path_through_closed_cells():
    for maze in ties():
        trace = search_trace(maze.walls, maze.start, maze.goal)
        path = shortest_path(maze.walls, maze.start, maze.goal)
        assert trace.path == path
        closed, frontier = trace.at(len(trace.expanded))
        assert set(path[:-1]) <= closed and maze.goal in frontier


def _drawn_paths(monkeypatch, colour):
    """Record the cells of every path drawn in ``colour`` by the maze renderer."""
    from app.ui.maze_view import MazeRenderer

    drawn: list[list] = []
    original = MazeRenderer.draw_path

    def record(self, surface, vp, path, path_colour, *args, **kwargs):
        if path_colour == colour:
            drawn.append([tuple(c) for c in path])
        return original(self, surface, vp, path, path_colour, *args, **kwargs)

    monkeypatch.setattr(MazeRenderer, "draw_path", record)
    return drawn


def test_every_view_draws_the_same_path(game, monkeypatch, tmp_path, capsys):  # noqa: F811
    from agents.learning.presets import app_default
    from app.commands import plan
    from app.scenes.editor import EditorScene
    from app.scenes.editor.search import SearchAnimation
    from app.scenes.replay import ReplayScene
    from app.scenes.train import TrainScene
    from app.scenes.train.controller import TrainController
    from app.ui.maze_view import ASTAR_PATH, SHORTEST

    maze = ties()[1]  # a generated 12x12 maze with a patrol and two shortest paths
    expected = shortest_path(maze.walls, maze.start, maze.goal)
    assert expected != astar(maze.walls, maze.start, maze.goal)

    shortest_drawn = _drawn_paths(monkeypatch, SHORTEST)
    editor = open_scene(game, EditorScene(game, maze))
    assert editor.status_path == expected and shortest_drawn[-1] == expected
    animation = SearchAnimation(maze.walls, maze.start, maze.goal)
    assert animation.trace.path == expected

    game.pop()
    train = open_scene(game, TrainScene(game, maze, episodes=1))
    astar_drawn = _drawn_paths(monkeypatch, ASTAR_PATH)
    game.run_frames(1)
    assert train.run.env.agent == maze.start and astar_drawn[-1] == expected

    controller = TrainController(maze, config=app_default("ddqna", episodes=1), eval_every=0)
    while controller.step_once():
        pass
    run_dir = controller.save_run(tmp_path / "runs")
    game.pop()
    shortest_drawn.clear()
    replay = open_scene(game, ReplayScene(game, run_dir))
    assert replay.shortest == expected and expected in shortest_drawn

    maze_file = tmp_path / "two.yaml"
    maze.save(maze_file)
    assert plan.run(argparse.Namespace(maze=str(maze_file))) == 0
    printed = capsys.readouterr().out.splitlines()[1]
    assert printed == "path: " + " -> ".join(f"({r},{c})" for r, c in expected)


def test_the_finished_search_is_held_long_enough_to_talk_about(game):  # noqa: F811
    from test_app_classroom import drawn_texts

    from app.scenes.editor import EditorScene

    maze = two_ways()
    scene = open_scene(game, EditorScene(game, maze))
    scene.toggle_search()
    search = scene.search
    seconds = search.steps / search.rate
    game.run_frames(int(10 * seconds) + 1, dt=0.1)
    assert search.done
    game.run_frames(60, dt=0.1)  # six seconds later the path is still shown, and said
    assert search.done and scene.search is search
    assert any(t.startswith("A* search done") for t in drawn_texts(game))
    game.run_frames(30, dt=0.1)  # then the search starts again
    assert not search.done and search.k < search.steps
