"""Counted nouns on screen: "1 obstacle", "1 waypoint", "1 wall", never "1 obstacles"."""

from __future__ import annotations

from test_app_classroom import drawn_texts
from test_app_scenes import game, open_scene  # noqa: F401  (fixture)

from app.ui.wording import count

from conftest import maze_from_rows


def test_count_says_one_in_the_singular():
    assert count(1, "obstacle") == "1 obstacle"
    assert count(0, "obstacle") == "0 obstacles" and count(2, "waypoint") == "2 waypoints"
    assert count(1, "maze", "mazes") == "1 maze" and count(3, "child", "children") == "3 children"


def test_the_editor_panel_counts_one_obstacle_one_waypoint_one_wall(game):  # noqa: F811
    from app.scenes.editor import EditorScene

    maze = maze_from_rows(
        ["S#...", ".....", "..O..", "....G"],
        obstacles=[{"cell": [2, 2], "motion": "patrol", "waypoints": [[2, 4]]}],
        name="one-of-each",
    )
    scene = open_scene(game, EditorScene(game, maze))
    scene.selected = (2, 2)
    text = " ".join(drawn_texts(game, frames=2))
    assert "1 wall, 1 obstacle" in text and "1 waypoint" in text
    assert "1 obstacles" not in text and "1 waypoints" not in text and "1 walls" not in text


def test_a_run_of_one_episode_is_described_in_the_singular():
    from agents.learning.presets import app_default
    from app.scenes.train.controller import TrainController

    maze = maze_from_rows(["S..", "...", "..G"], name="tiny")
    c = TrainController(maze, config=app_default("ddqna", episodes=3), eval_every=0)
    while c.episodes_done < 1:
        c.step_once()
    assert c.describe().endswith("on tiny, 1 episode")
