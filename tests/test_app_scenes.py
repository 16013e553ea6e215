"""The app scenes driven by posted pygame events through the real loop (SDL dummy driver)."""

from __future__ import annotations

import os

os.environ["SDL_VIDEODRIVER"] = "dummy"
os.environ["SDL_AUDIODRIVER"] = "dummy"
os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

import pygame  # noqa: E402


def post(event_type, **attrs) -> None:
    """Post one pygame event."""
    pygame.event.post(pygame.event.Event(event_type, **attrs))


def click_at(game, pos, button: int = 1, frames: int = 2) -> None:
    """Mouse down and up at ``pos``, then run ``frames`` frames (a button's command runs in the UI update)."""
    pos = (int(pos[0]), int(pos[1]))
    post(pygame.MOUSEMOTION, pos=pos, rel=(0, 0), buttons=(0, 0, 0))
    post(pygame.MOUSEBUTTONDOWN, pos=pos, button=button)
    post(pygame.MOUSEBUTTONUP, pos=pos, button=button)
    game.run_frames(frames)


def click(game, widget, frames: int = 2) -> None:
    """Click a pygame-gui widget at the centre of its rect."""
    click_at(game, widget.rect.center, frames=frames)


def press(game, key: int, mod: int = 0, frames: int = 1) -> None:
    """Key down and up."""
    post(pygame.KEYDOWN, key=key, mod=mod, unicode="", scancode=0)
    post(pygame.KEYUP, key=key, mod=mod, unicode="", scancode=0)
    game.run_frames(frames)


def drag(game, points, button: int = 1) -> None:
    """Press at the first point, move through the others, release at the last."""
    points = [(int(x), int(y)) for x, y in points]
    held = (button == 1, button == 2, button == 3)
    post(pygame.MOUSEMOTION, pos=points[0], rel=(0, 0), buttons=(0, 0, 0))
    post(pygame.MOUSEBUTTONDOWN, pos=points[0], button=button)
    for a, b in zip(points, points[1:]):
        post(pygame.MOUSEMOTION, pos=b, rel=(b[0] - a[0], b[1] - a[1]), buttons=held)
    post(pygame.MOUSEBUTTONUP, pos=points[-1], button=button)
    game.run_frames(2)


def button_with_text(scene, text: str):
    """The scene's button showing ``text``."""
    from pygame_gui.elements import UIButton

    for widget in scene._widgets:
        if isinstance(widget, UIButton) and widget.text == text:
            return widget
    raise LookupError(
        f"no button {text!r} in {scene.name}: {[getattr(w, 'text', None) for w in scene._widgets]}"
    )


import json  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
import pytest  # noqa: E402

from agents.runs.folder import load_run  # noqa: E402
from sim.generate import generate_maze  # noqa: E402
from sim.maze import Maze  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
PAPER = ROOT / "saves" / "mazes" / "paper"


@pytest.fixture
def game(tmp_path):
    """A headless 1280x800 game whose files all go to ``tmp_path``."""
    import torch

    torch.set_num_threads(1)
    from app.core.game import Game

    g = Game(size=(1280, 800), seed=0, screenshot_dir=tmp_path / "shots")
    pygame.event.clear()
    g.mazes_dir = tmp_path / "mazes"
    g.mazes_dir.mkdir()
    g.runs_dir = tmp_path / "runs"
    g.runs_dir.mkdir()
    yield g
    g.shutdown()


def open_scene(game, scene):
    game.push(scene)
    game.run_frames(2)
    assert game.scene is scene
    return scene


def editor(game, maze=None):
    from app.scenes.editor import EditorScene

    return open_scene(game, EditorScene(game, maze))


def centre(scene, cell):
    return scene.viewport.centre(cell)


# ---------------------------------------------------------------------- editor
def test_paint_erase_undo_redo(game):
    scene = editor(game)
    model = scene.model
    assert not model.walls.any()
    drag(game, [centre(scene, (3, 1)), centre(scene, (3, 6))])  # one fast motion: no gaps
    assert model.walls[3, 1:7].all() and model.walls.sum() == 6
    drag(game, [centre(scene, (3, 2)), centre(scene, (3, 3))], button=3)
    assert not model.walls[3, 2] and not model.walls[3, 3] and model.walls.sum() == 4
    press(game, pygame.K_z, pygame.KMOD_CTRL)
    assert model.walls.sum() == 6
    press(game, pygame.K_z, pygame.KMOD_CTRL)
    assert model.walls.sum() == 0
    press(game, pygame.K_y, pygame.KMOD_CTRL)
    assert model.walls.sum() == 6
    # walls never cover the start or goal
    drag(game, [centre(scene, (0, 2)), centre(scene, (0, 0))])
    assert not model.walls[0, 0] and model.walls[0, 1] and model.start == (0, 0)


def test_drag_start_goal_and_obstacles(game):
    scene = editor(game)
    model = scene.model
    start, goal = model.start, model.goal
    model.paint_wall((5, 6))
    drag(game, [centre(scene, start), centre(scene, (4, 4)), centre(scene, (5, 5))])
    assert model.start == (5, 5) and not model.walls.sum() == 0
    drag(game, [centre(scene, (5, 5)), centre(scene, (5, 6))])  # onto a wall: it stays (the wall is kept)
    assert model.start == (5, 5) and model.walls[5, 6]
    drag(game, [centre(scene, goal), centre(scene, (2, 2))])
    assert model.goal == (2, 2)
    model.place_obstacle((7, 7), "patrol")
    model.add_waypoint((7, 7), (7, 9))
    drag(game, [centre(scene, (7, 7)), centre(scene, (8, 7))])
    assert (8, 7) in model.obstacles and (7, 7) not in model.obstacles
    assert model.obstacles[(8, 7)] == ("patrol", ((7, 9),)) and scene.selected == (8, 7)
    press(game, pygame.K_z, pygame.KMOD_CTRL)  # one drag, one undo step
    assert (7, 7) in model.obstacles and model.goal == (2, 2)


def test_place_start_goal_obstacles_waypoints(game):
    scene = editor(game)
    model = scene.model
    click(game, button_with_text(scene, "Start"))
    click_at(game, centre(scene, (2, 2)))
    click(game, button_with_text(scene, "Goal"))
    click_at(game, centre(scene, (9, 10)))
    assert model.start == (2, 2) and model.goal == (9, 10)
    click(game, button_with_text(scene, "Obstacle"))
    click_at(game, centre(scene, (5, 5)))
    click_at(game, centre(scene, (7, 3)))
    assert model.obstacles[(5, 5)] == ("random_walk", ()) and (7, 3) in model.obstacles
    assert scene.selected == (7, 3)
    click(game, button_with_text(scene, "Waypoint"))
    click_at(game, centre(scene, (7, 8)))
    click_at(game, centre(scene, (3, 8)))
    assert model.obstacles[(7, 3)] == ("patrol", ((7, 8), (3, 8)))
    maze = model.to_maze()
    maze.validate()
    assert Maze.from_text(maze.to_text()) == maze
    # static via the keyboard tool keys and the motion model of the selected obstacle
    scene.set_tool("obstacle")
    click_at(game, centre(scene, (5, 5)))
    assert scene.selected == (5, 5)
    model.begin()
    model.set_motion((5, 5), "static")
    model.end()
    assert model.obstacles[(5, 5)][0] == "static"
    press(game, pygame.K_1)
    assert scene.tool == "wall"


def test_validate_and_invalid_maze_cannot_be_trained(game):
    scene = editor(game)
    click(game, button_with_text(scene, "Validate"))
    assert (
        scene.status_problem is None and scene.status_path[0] == (0, 0) and scene.status_path[-1] == (11, 11)
    )
    assert "valid" in game.message
    # wall in the goal at (11, 11)
    drag(game, [centre(scene, (10, 10)), centre(scene, (10, 11))])
    drag(game, [centre(scene, (11, 10)), centre(scene, (11, 10))])
    click(game, button_with_text(scene, "Validate"))
    assert scene.status_path is None and "cannot be reached" in scene.status_problem
    assert "cannot be reached" in game.message
    click(game, button_with_text(scene, "Train"))
    game.run_frames(2)
    assert game.scene is scene and "cannot train" in game.message and "cannot be reached" in game.message
    # a patrol without waypoints is refused with Maze.validate's reason
    press(game, pygame.K_z, pygame.KMOD_CTRL)
    press(game, pygame.K_z, pygame.KMOD_CTRL)
    scene.model.begin()
    scene.model.place_obstacle((5, 5), "patrol")
    scene.model.end()
    scene.validate()
    assert "patrol needs at least one waypoint" in scene.status_problem


def test_generate_from_the_form(game):
    scene = editor(game)
    click(game, button_with_text(scene, "Generate…"))
    form = game.windows[-1]
    for key, value in (("rows", "9"), ("cols", "14"), ("density", "0.2"), ("obstacles", "2"), ("seed", "7")):
        form.inputs[key].set_text(value)
    click(game, form.button("Generate"), frames=3)
    expected = generate_maze(9, 14, density=0.2, n_dynamic=2, seed=7)
    assert scene.model.to_maze() == expected and not game.windows
    assert scene.status_problem is None
    # the form shows the seed of the maze on screen (its name ends -s7)
    click(game, button_with_text(scene, "Generate…"))
    assert expected.name.endswith("-s7") and game.windows[-1].inputs["seed"].get_text() == "7"
    press(game, pygame.K_ESCAPE)
    press(game, pygame.K_z, pygame.KMOD_CTRL)
    assert scene.model.rows == 12 and not scene.model.walls.any()
    click(game, button_with_text(scene, "Generate…"))
    game.windows[-1].inputs["rows"].set_text("x")
    click(game, game.windows[-1].button("Generate"), frames=3)
    assert "whole numbers" in game.message and game.windows  # the form stays open to be corrected


def pick_in_dialog(game, path):
    """Choose ``path`` in the open UIFileDialog and press its OK button."""
    dialog = game.dialog
    assert dialog is not None
    dialog.current_file_path = Path(path)
    dialog.file_path_text_line.set_text(str(path))
    dialog.ok_button.enable()
    click(game, dialog.ok_button, frames=3)
    assert game.dialog is None


def test_save_and_open_through_the_file_dialog(game, tmp_path):
    scene = editor(game, generate_maze(10, 10, n_dynamic=1, seed=3))
    saved = scene.model.to_maze()
    click(game, button_with_text(scene, "Save…"))
    target = game.mazes_dir / "mine.yaml"
    assert not game.dialog.delete_button.visible
    pick_in_dialog(game, target)
    assert target.is_file()
    loaded = Maze.load(target)
    assert (
        np.array_equal(loaded.walls, saved.walls)
        and loaded.obstacles == saved.obstacles
        and loaded.name == "mine"
    )
    # change the maze, then open the file again
    scene.model.blank(6, 6)
    scene._revalidate()
    press(game, pygame.K_o, pygame.KMOD_CTRL)
    click(game, game.modal.button_labelled("Discard changes"), frames=2)  # unsaved edits: asked first
    pick_in_dialog(game, target)
    assert scene.model.to_maze() == loaded
    # a broken file is reported in the window, not raised
    bad = game.mazes_dir / "bad.yaml"
    bad.write_text("format: ddqna-maze/1\ngrid:\n  - 'S..'\n  - '...'\n  - '...'\n")
    click(game, button_with_text(scene, "Open…"))
    pick_in_dialog(game, bad)
    assert "no goal" in game.message
    # Esc closes a dialog first, then goes back to the menu
    from app.scenes.menu import MenuScene

    game.replace(MenuScene(game))
    game.run_frames(1)
    game.push(scene)
    game.run_frames(1)
    click(game, button_with_text(scene, "Open…"))
    press(game, pygame.K_ESCAPE)
    assert game.dialog is None and game.scene is scene
    press(game, pygame.K_ESCAPE, frames=2)
    assert isinstance(game.scene, MenuScene)


# ---------------------------------------------------------------------- menu -> editor -> train -> replay
def test_menu_paper_train_save_replay(game):
    from app.scenes.editor import EditorScene
    from app.scenes.menu import MenuScene
    from app.scenes.replay import ReplayScene
    from app.scenes.train import TrainScene

    menu = open_scene(game, MenuScene(game))
    click(game, button_with_text(menu, "Open"), frames=3)
    assert isinstance(game.scene, EditorScene) and game.scene.model.name == "env-01"
    click(game, button_with_text(game.scene, "Train"), frames=3)
    train = game.scene
    assert isinstance(train, TrainScene) and train.algo == "ddqna"
    for _ in range(5):
        press(game, pygame.K_n)
    assert train.run.env_steps == 5 and train.last is not None
    assert train.last.source in ("random", "astar", "network")
    click(game, button_with_text(train, "End episode"), frames=30)
    assert len(train.run.history) >= 1 and train.rewards and train.goal_rate
    press(game, pygame.K_SPACE)
    train.set_speed(9)
    game.run_frames(30)
    assert train.playing and train.run.env_steps > 40
    press(game, pygame.K_SPACE)
    steps = train.run.env_steps
    game.run_frames(5)
    assert train.run.env_steps == steps  # paused
    press(game, pygame.K_s, pygame.KMOD_CTRL, frames=2)
    out = train.saved_dir
    assert out is not None and out.parent == game.runs_dir
    run = load_run(out)
    assert run.algo == "ddqna" and run.maze.name == "env-01"
    stats = json.loads((out / "train.json").read_text())
    assert stats["env_steps"] == train.run.env_steps and stats["episodes"] == len(train.run.history)
    assert (out / "metrics.csv").read_text().count("\n") == len(train.run.history) + 1
    # replay the saved run: it tests itself on opening (20 episodes), then 3 test episodes on
    # request, pick one, step, scrub, play
    click(game, button_with_text(train, "Replay"), frames=3)
    replay = game.scene
    assert isinstance(replay, ReplayScene)
    replay.wait_for_tests()
    game.run_frames(2)
    assert len(replay.episodes) == 20
    replay.entries["episodes"].set_text("3")
    click(game, button_with_text(replay, "Run tests"))
    replay.wait_for_tests()
    game.run_frames(2)
    assert len(replay.episodes) == 3 and len(replay.table.item_list) == 3
    assert replay.summary["episodes"] == 3
    press(game, pygame.K_DOWN)
    assert replay.selected == 1 and replay.t == 0
    press(game, pygame.K_SPACE)  # pause
    press(game, pygame.K_RIGHT)
    assert replay.t == min(1, replay.length - 1)
    press(game, pygame.K_END)
    assert replay.t == replay.length - 1
    press(game, pygame.K_HOME)
    assert replay.t == 0
    if replay.length > 1:  # the scrub bar's arrow moves one step
        click(game, replay.scrub.right_button, frames=4)
        assert replay.t == 1 and not replay.playing
    press(game, pygame.K_HOME)
    press(game, pygame.K_SPACE)
    game.run_frames(60)
    assert replay.t > 0 or replay.length == 1
    # Esc goes back: replay -> train -> editor
    press(game, pygame.K_ESCAPE, frames=2)
    assert game.scene is train
    press(game, pygame.K_ESCAPE, frames=2)
    assert isinstance(game.scene, EditorScene)


def test_train_overlays_speed_p_and_algo(game):
    from app.scenes.train import SPEEDS, TrainScene

    train = open_scene(game, TrainScene(game, Maze.load(PAPER / "env-11-k3.yaml")))
    # 1 step/s: the accumulator gives one step per simulated second
    train.set_speed(0)
    press(game, pygame.K_SPACE)
    game.run_frames(119)
    assert train.run.env_steps == 2
    train.set_speed(SPEEDS.index(10))
    steps = train.run.env_steps
    game.run_frames(60)
    assert 9 <= train.run.env_steps - steps <= 11
    # Q heatmap: a few recomputations a second, not one per frame
    calls = []
    original = train.compute_q
    train.compute_q = lambda: (calls.append(1), original())
    press(game, pygame.K_q)
    assert train.show_q
    game.run_frames(60)
    assert train.q_grid is not None and 1 <= len(calls) <= 6
    values, greedy = train.q_grid
    assert np.isnan(values[train.maze.walls]).all() and np.isfinite(values[~train.maze.walls]).all()
    press(game, pygame.K_a)
    assert not train.show_astar
    press(game, pygame.K_a)
    # the p slider's right arrow adds 0.05, applied from the next step
    click(game, train.p_slider.right_button, frames=4)
    assert train.run.guidance_p == pytest.approx(0.55)
    # another algorithm restarts with its preset (after asking: the run is not saved); p is fixed for it
    train.choose_algo("ddqn")
    game.run_frames(2)
    assert game.modal is not None and train.algo == "ddqna"
    click(game, game.modal.button_labelled("Discard run"), frames=3)
    assert train.config.reward == "standard" and train.run.guidance_p == 0.0 and not train.p_slider.is_enabled
    press(game, pygame.K_n)
    assert train.run.env_steps == 1 and set(train.last.reward_terms) <= {"step", "goal", "collision"}


def test_global_keys_screenshot_help_scale_resize(game):
    from app.scenes.menu import MenuScene

    open_scene(game, MenuScene(game))
    press(game, pygame.K_F12, frames=2)
    shots = list(game.screenshot_dir.glob("menu-*.png"))
    assert len(shots) == 1 and pygame.image.load(str(shots[0])).get_size() == (1280, 800)
    press(game, pygame.K_F1)
    assert game.help_visible
    press(game, pygame.K_x)
    assert not game.help_visible
    press(game, pygame.K_F2, frames=2)
    assert game.ui_scale == 1.5
    big = game.scene.new_button.rect.height
    game.set_ui_scale(1.0)
    game.run_frames(1)
    assert game.scene.new_button.rect.height < big
    scene = editor(game, Maze.load(PAPER / "env-09-k1.yaml"))
    post(pygame.VIDEORESIZE, size=(900, 640), w=900, h=640)
    game.run_frames(2)
    assert game.size == (900, 640)
    vp = scene.viewport.rect
    assert vp.right <= 900 and vp.bottom <= 640 and vp.width >= 12 * 20
    press(game, pygame.K_F11, frames=2)
    press(game, pygame.K_F11, frames=2)
    assert not game.fullscreen


def test_open_run_errors_are_shown(game, tmp_path):
    from app.scenes.menu import MenuScene

    menu = open_scene(game, MenuScene(game))
    menu.open_run_path(tmp_path)
    game.run_frames(1)
    # said once, in the window (not again on the message line)
    assert "run.yaml" in game.modal.message and game.message == "" and game.scene is menu
    press(game, pygame.K_ESCAPE, frames=2)
    menu.open_maze_path(tmp_path / "missing.yaml")
    assert "no such file" in game.message


def test_plot_panel_refreshes_within_two_seconds():
    from app.ui.plots import PlotPanel, column_means, moving_average
    from app.ui.text import TextCache

    surface = pygame.Surface((300, 120))
    panel = PlotPanel("reward", (255, 255, 255), refresh=0.5, smooth=3)
    text = TextCache()
    rect = pygame.Rect(0, 0, 300, 120)
    panel.draw(surface, rect, [1.0, 2.0], text, 14, now=0.0)
    panel.draw(surface, rect, [1.0, 2.0, 3.0], text, 14, now=0.2)
    assert panel.renders == 1  # throttled
    panel.draw(surface, rect, [1.0, 2.0, 3.0], text, 14, now=0.6)
    assert panel.renders == 2
    panel.draw(surface, rect, [1.0, 2.0, 3.0], text, 14, now=5.0)
    assert panel.renders == 2  # no new data, no redraw
    assert list(moving_average(np.array([0.0, 2.0, 4.0, 6.0]), 2)) == [0.0, 1.0, 3.0, 5.0]
    assert list(column_means(np.arange(10.0), 5)) == [0.5, 2.5, 4.5, 6.5, 8.5]


def test_only_the_text_entrys_lost_selection_index_error_is_dropped(game, monkeypatch):
    """pygame-gui's "No selected rows." IndexError (a known text-entry fault) drops the event;
    any other IndexError from the UI is a fault and reaches the caller."""
    errors = iter([IndexError("No selected rows."), IndexError("list index out of range")])

    def process_events(event):
        raise next(errors)

    monkeypatch.setattr(game.manager, "process_events", process_events)
    key = pygame.event.Event(pygame.KEYDOWN, key=pygame.K_a, mod=0, unicode="a", scancode=0)
    game.handle_event(key)  # dropped
    with pytest.raises(IndexError, match="list index out of range"):
        game.handle_event(key)
