"""The app as a class uses it, by posted events: nothing lost without a question, results kept,
an honest learning curve, markers and controls that say what they are."""

from __future__ import annotations

import json

import numpy as np
import pytest
from test_app_scenes import PAPER, button_with_text, click, game, open_scene, post, press, pygame  # noqa: F401

from agents.learning.config import AgentConfig
from sim.maze import Maze

SMALL = {"hidden": 16, "batch_size": 8, "learning_starts": 16}


def train_scene(game, episodes: int = 2000, **kwargs):
    """A train scene on env-01 with a small network (fast steps)."""
    from app.scenes.train import TrainScene

    config = AgentConfig.for_algo("ddqna", episodes=episodes, **SMALL)
    return open_scene(game, TrainScene(game, Maze.load(PAPER / "env-01.yaml"), config=config, **kwargs))


def drawn_texts(game, frames: int = 1) -> list[str]:
    """The strings the next frame draws through the text cache."""
    game.text.record = []
    game.run_frames(frames)
    texts = [text for text, _ in game.text.record]
    game.text.record = None
    return texts


def test_restart_asks_and_cancel_keeps_the_run(game):
    train = train_scene(game)
    for _ in range(5):
        press(game, pygame.K_n)
    trainer = train.trainer
    press(game, pygame.K_r, frames=2)
    assert game.modal is not None and [b.text for b in game.modal.buttons] == [
        "Save run",
        "Discard run",
        "Cancel",
    ]
    click(game, game.modal.button_labelled("Cancel"), frames=2)
    assert train.trainer is trainer and train.run.env_steps == 5
    press(game, pygame.K_r, frames=2)
    click(game, game.modal.button_labelled("Save run"), frames=3)
    saved = list(game.runs_dir.iterdir())
    assert len(saved) == 1 and (saved[0] / "model.pt").is_file()
    assert train.trainer is not trainer and train.run.env_steps == 0
    press(game, pygame.K_r, frames=2)  # nothing to lose: no question
    assert game.modal is None


def test_quitting_with_an_unsaved_run_asks(game):
    train = train_scene(game)
    press(game, pygame.K_n)
    while train.run.episode < 1:  # one whole episode: a run worth saving
        train.step_once()
    post(pygame.QUIT)
    game.run_frames(2)
    assert game.running and game.modal is not None and "not saved" in game.modal.message
    click(game, game.modal.button_labelled("Cancel"), frames=2)
    assert game.running and game.scene is train
    post(pygame.QUIT)
    game.run_frames(2)
    click(game, game.modal.button_labelled("Quit without saving"), frames=2)
    assert not game.running


def test_train_again_from_the_editor_offers_to_continue(game):
    from app.scenes.editor import EditorScene

    editor = open_scene(game, EditorScene(game, Maze.load(PAPER / "env-01.yaml")))
    click(game, button_with_text(editor, "Train"), frames=3)
    train = game.scene
    for _ in range(4):
        press(game, pygame.K_n)
    controller = train.controller
    click(game, button_with_text(train, "Back"), frames=3)
    assert game.scene is editor
    click(game, button_with_text(editor, "Train"), frames=3)
    labels = [b.text for b in game.modal.buttons]
    assert labels == ["Continue it", "Save it, start new", "Discard it, start new", "Cancel"]
    click(game, game.modal.button_labelled("Continue it"), frames=3)
    assert game.scene.controller is controller and game.scene.run.env_steps == 4
    click(game, button_with_text(game.scene, "Back"), frames=3)
    free = next(
        (r, c)
        for r in range(10)
        for c in range(10)
        if editor.model.free((r, c)) and editor.model.paint_wall((r, c))
    )
    assert editor.model.walls[free]  # another maze: continuing is not offered, losing the run is asked
    editor._revalidate()
    click(game, button_with_text(editor, "Train"), frames=3)
    assert [b.text for b in game.modal.buttons] == ["Save it, start new", "Discard it, start new", "Cancel"]
    click(game, game.modal.button_labelled("Discard it, start new"), frames=3)
    assert game.scene.controller is not controller and game.scene.run.env_steps == 0


def test_finished_run_says_so_and_trains_more(game):
    train = train_scene(game, episodes=2)
    while not train.controller.finished:
        train.step_once()
    press(game, pygame.K_n)
    assert "training finished" in game.message
    texts = drawn_texts(game)
    assert any("Training finished" in t for t in texts)
    assert train.play_button.text == f"Train {train.more_episodes} more"
    click(game, train.play_button, frames=2)
    assert (
        not train.controller.finished and train.config.episodes == 2 + train.more_episodes and train.playing
    )


def test_settings_show_defaults_and_train_applies_them(game):
    train = train_scene(game)
    click(game, button_with_text(train, "Settings…"), frames=2)
    form = game.windows[-1]
    labels = [label.text for label in form.labels]
    # the defaults are the classroom agent's, the values the window opens with
    assert "ε decay (default 0.9977)" in labels and "episodes (default 200)" in labels
    assert any(label.startswith("discount γ (default 0.99)") for label in labels)
    assert "learning rate (default 0.0001)" in labels
    form.inputs["episodes"].set_text("7")
    form.inputs["gamma"].set_text("0.9")
    click(game, form.button("Tests and mazes…"), frames=3)  # the second page keeps the first one's values
    form = game.windows[-1]
    form.inputs["eval_every"].set_text("3")
    click(game, form.button("Train with these settings"), frames=3)
    assert train.config.episodes == 7 and train.config.gamma == 0.9 and train.controller.eval_every == 3
    click(game, button_with_text(train, "Settings…"), frames=2)
    game.windows[-1].inputs["gamma"].set_text("2")
    click(game, game.windows[-1].button("Train with these settings"), frames=3)
    assert "gamma" in game.message and game.windows and train.config.gamma == 0.9  # refused, the form stays


def test_test_goal_rate_beside_the_training_one_and_headers_agree(game):
    train = train_scene(game, episodes=8)
    train.controller.eval_every = 4
    train.controller.restart(config=train.config)
    while not train.controller.finished:
        train.step_once()
    train.controller.finish_evaluation()
    rows = train.controller.eval_rows
    assert [r["episode"] for r in rows] == [4, 8]
    from test_app_class_success import panel_texts

    texts = drawn_texts(game)
    assert "training (with A* and ε)" in texts and "test (the network alone)" in texts
    rate = f"{train.controller.goal_rate[-1]:.0f}"
    test = f"{100 * rows[-1]['goal_rate']:.0f}"
    assert f"{rate} %" in texts and f"{test} %" in texts
    assert f"training {rate} · test {test}" in texts  # the plot header shows the panel's numbers
    mean = f"{train.controller.reward_mean:+.0f}"
    assert f"mean of last 100: {mean}" in texts and mean in panel_texts(game, train.panel.text).split()


def test_action_counters_add_up_over_the_run(game):
    train = train_scene(game)
    while train.run.episode < 3:
        train.step_once()
    total = sum(train.controller.sources_total.values())
    assert total == train.run.env_steps and total > sum(train.run.ep_sources.values())


def test_hovering_a_cell_in_the_q_map_shows_its_eight_values(game):
    from sim.constants import Action

    train = train_scene(game)
    press(game, pygame.K_q, frames=2)
    train.compute_q()
    cell = (1, 1)
    post(pygame.MOUSEMOTION, pos=train.viewport.centre(cell), rel=(0, 0), buttons=(0, 0, 0))
    texts = drawn_texts(game, frames=2)
    q = train.controller.q_grid[2][cell]
    from app.ui.wording import fmt_q

    allowed = train.run.env.action_mask(cell)
    assert any(t.startswith(f"row 2, column 2: greedy move {Action(int(np.argmax(q))).name}") for t in texts)
    assert any(t.startswith(f"N {fmt_q(q[0]) if allowed[0] else 'blocked'}") for t in texts)


def test_replay_tests_are_kept_in_the_run_folder(game):
    from app.scenes.replay import ReplayScene

    train = train_scene(game, episodes=3)
    while not train.controller.finished:
        train.step_once()
    out = train.save_run()
    replay = open_scene(game, ReplayScene(game, out))
    assert not replay.episodes
    replay.entries["episodes"].set_text("4")
    click(game, replay.test_button, frames=2)
    replay.wait_for_tests()
    game.run_frames(2)
    summary = json.loads((out / "test.json").read_text())
    assert summary["episodes"] == 4 and (out / "test_episodes.json").is_file()
    again = ReplayScene(game, out)
    assert len(again.episodes) == 4 and again.summary["goal_rate"] == summary["goal_rate"]


def test_markers_and_names():
    from app.scenes.replay import MAZE_BUTTON_EDITOR
    from app.ui.maze_view import LEGEND, MOTION_LETTERS

    assert not set(MOTION_LETTERS.values()) & set(".#SGO")  # no letter of the maze file format
    assert [label for label, _ in LEGEND][:2] == ["start", "goal"]
    assert "Test on" in MAZE_BUTTON_EDITOR


@pytest.mark.parametrize("scene_name", ["editor", "train", "replay"])
def test_every_scene_has_a_back_button(game, scene_name, tmp_path):
    from app.scenes.menu import MenuScene

    open_scene(game, MenuScene(game))
    if scene_name == "replay":
        train = train_scene(game, episodes=1)
        while not train.controller.finished:
            train.step_once()
        out = train.save_run()
        scene = game.open_scene("replay", run_dir=out)
    else:
        scene = game.open_scene(scene_name, maze=Maze.load(PAPER / "env-01.yaml"))
    game.run_frames(2)
    assert game.scene is scene
    below = game.scenes[-2]
    click(game, button_with_text(scene, "Back"), frames=3)
    assert game.scene is below


def test_the_run_picker_lists_folders_only(game):
    from app.scenes.menu import MenuScene

    (game.runs_dir / "a-run").mkdir()
    (game.runs_dir / "notes.txt").write_text("not a run")
    menu = open_scene(game, MenuScene(game))
    click(game, button_with_text(menu, "Open run…"), frames=2)
    names = [item if isinstance(item, str) else item[0] for item in game.dialog.current_file_list]
    assert "a-run" in names and "notes.txt" not in names


def test_errors_use_the_apps_words():
    from app.ui.dialogs import app_wording

    text = app_wording(
        "x: the run was trained on a 10x10 maze with position observations; it cannot drive a 12x12 maze "
        "(train a run on this maze, or use --obs local)"
    )
    assert "--obs" not in text and "Settings…" in text


def test_the_settings_defaults_are_the_presets_the_run_is():
    """A run of the paper's DDQNA shows the paper's values as defaults (2000 episodes, Adam at
    0.003), the classroom agent its own; a run whose settings were edited shows what the app
    starts its algorithm with, so a student can type the default back."""
    from agents.learning.presets import preset_config
    from app.scenes.train.settings import settings_defaults

    paper, classroom = preset_config("paper"), preset_config("classroom")
    # the paper's run stays the paper's after the p slider or the window changed a value
    for changed in (paper, paper.replace(guidance_p=0.8), paper.replace(gamma=0.9, episodes=50)):
        assert settings_defaults(changed, "ddqna", False) == paper
    assert (
        settings_defaults(paper, "ddqna", False).episodes,
        settings_defaults(paper, "ddqna", False).learning_rate,
    ) == (2000, 0.003)
    assert settings_defaults(classroom, "ddqna", False) == classroom
    edited = classroom.replace(learning_rate=0.01)
    assert settings_defaults(edited, "ddqna", False) == classroom


def test_replay_from_the_train_view_tests_the_run_at_once(game):
    """The Replay button says "save and test the run": the replay opens with its test episodes
    running, not on an empty list that waits for Run tests."""
    train = train_scene(game, episodes=3)
    while not train.controller.finished:
        train.step_once()
    click(game, button_with_text(train, "Replay"), frames=2)
    replay = game.scene
    assert replay.name == "replay"
    replay.wait_for_tests()
    game.run_frames(2)
    assert (
        len(replay.episodes) == int(replay.n_episodes) and (replay.run_dir / "test_episodes.json").is_file()
    )


def test_the_replay_names_the_shipped_agent_as_the_editor_does(game):
    """Test run… with the shipped seeing agent: its replay is headed "Seeing agent on <maze>",
    not by the settings of a run that is not the user's."""
    from agents.runs.shipped import SEEING_AGENT
    from app.scenes.replay import ReplayScene
    from app.ui.wording import SEEING_BUTTON

    replay = ReplayScene(game, SEEING_AGENT)
    assert replay.heading_text(game.px(20), 10_000) == f"{SEEING_BUTTON} on {replay.maze.name}"


def test_a_replay_left_while_its_tests_run_still_keeps_them(game):
    """Replay opened from the train view starts its tests; Back before they end used to lose
    them (only the open scene collected them): the worker now writes them to the run folder."""
    train = train_scene(game, episodes=3)
    while not train.controller.finished:
        train.step_once()
    click(game, button_with_text(train, "Replay"), frames=1)
    replay = game.scene
    assert replay.name == "replay" and replay.testing
    press(game, pygame.K_ESCAPE)  # back to the train view at once
    assert game.scene is train
    replay._thread.join(60)
    summary = json.loads((replay.run_dir / "test.json").read_text())
    assert summary["episodes"] == int(replay.n_episodes) and (replay.run_dir / "test_episodes.json").is_file()
