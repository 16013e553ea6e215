"""The editor's "Train after…": a maze trains after a saved run (the paper's maze-after-maze
training, Section 4.1) by posted events under SDL's dummy driver: the train view starts from
the run's network and says so; a run that does not fit is a message and the editor stays."""

from __future__ import annotations

import torch
from test_app_class_success import drawn_texts
from test_app_scenes import (  # noqa: F401  (the game fixture)
    PAPER,
    button_with_text,
    click,
    game,
    open_scene,
    pick_in_dialog,
    press,
    pygame,
)

from agents.learning.config import AgentConfig
from sim.maze import Maze

from conftest import ROOT

SMALL = {"hidden": 16, "batch_size": 8, "learning_starts": 16}


def saved_run(folder):
    """Three short episodes of the app's default agent on env-01, saved: (run folder, weights)."""
    from app.scenes.train.controller import TrainController

    config = AgentConfig.for_algo("ddqna", episodes=3, max_steps=30, obs="onehot", action_mask=True, **SMALL)
    c = TrainController(Maze.load(PAPER / "env-01.yaml"), config=config)
    while c.step_once():
        pass
    return c.save_run(folder), c.trainer.weights(0)


def test_a_maze_trains_after_a_saved_run(game, tmp_path):
    from app.scenes.editor import EditorScene
    from app.scenes.train import TrainScene

    run, weights = saved_run(tmp_path / "runs")
    editor = open_scene(game, EditorScene(game, Maze.load(PAPER / "env-02.yaml")))
    click(game, button_with_text(editor, "Train after…"))
    pick_in_dialog(game, run)
    game.run_frames(2)
    train = game.scene
    assert isinstance(train, TrainScene) and train.controller.base_maze.name == "env-02"
    assert train.controller.run.started_from == run.name and train.controller.run.episode == 0
    start = train.controller.trainer.weights(0)
    assert all(torch.equal(start[name], weights[name]) for name in weights)
    texts = drawn_texts(game, frames=2)
    assert "on env-02" in " ".join(texts) and f"after the run {run.name}" in texts


def test_a_projector_names_the_run_it_started_after_under_details(tmp_path):
    from app.core.game import Game
    from app.scenes.train import TrainScene
    from app.scenes.train.controller import TrainController

    run, weights = saved_run(tmp_path / "runs")
    controller = TrainController.after(Maze.load(PAPER / "env-02.yaml"), run, episodes=7)
    assert controller.config.episodes == 7 and controller.run.started_from == run.name
    start = controller.trainer.weights(0)
    assert all(torch.equal(start[name], weights[name]) for name in weights)
    game = Game(size=(1280, 800), ui_scale=2.0, autosave_dir=None)
    try:
        train = open_scene(game, TrainScene(game, controller.base_maze, controller=controller))
        assert train.projector
        assert run.name not in " ".join(drawn_texts(game, frames=2))  # the numbers first
        press(game, pygame.K_d, frames=2)
        assert f"after the run {run.name}" in " ".join(drawn_texts(game, frames=2))  # wrapped
    finally:
        game.text.record = None
        game.shutdown()


def test_a_run_that_does_not_fit_the_maze_is_a_message_and_the_editor_stays(game, tmp_path):
    from app.scenes.editor import EditorScene
    from app.ui.dialogs import ChoiceDialog

    run, _ = saved_run(tmp_path / "runs")
    painted = Maze.load(ROOT / "saves" / "mazes" / "classroom" / "painted-corridor.yaml")  # 12x12
    editor = open_scene(game, EditorScene(game, painted))
    click(game, button_with_text(editor, "Train after…"))
    pick_in_dialog(game, run)
    game.run_frames(2)
    assert game.scene is editor and isinstance(game.modal, ChoiceDialog)
    assert "does not fit" in game.modal.text_block.html_text
    press(game, pygame.K_ESCAPE, frames=2)
    assert game.modal is None
    click(game, button_with_text(editor, "Train after…"))
    pick_in_dialog(game, tmp_path)  # a folder that is no run
    game.run_frames(2)
    assert game.scene is editor and isinstance(game.modal, ChoiceDialog)
