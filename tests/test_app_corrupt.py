"""Corrupt runs in the app: a dialog with the problem, never a crash.

Each run folder is opened the way a user does it, with the menu's "Open run…" file dialog;
the app must stay on the menu and show a message window naming the problem.
"""

from __future__ import annotations

import shutil

import pytest
from test_app_scenes import PAPER, button_with_text, click, game, open_scene, pick_in_dialog, press, pygame  # noqa: F401

from sim.maze import Maze  # noqa: E402


@pytest.fixture(scope="module")
def good_run(tmp_path_factory):
    """A valid (untrained) ddqna run folder on env-01."""
    import torch

    from agents.learning.config import AgentConfig
    from agents.learning.trainer import Trainer
    from agents.runs.folder import write_run

    torch.set_num_threads(1)
    maze = Maze.load(PAPER / "env-01.yaml")
    config = AgentConfig.for_algo("ddqna", episodes=5)
    trainer = Trainer.single(maze, config, 0)
    out = tmp_path_factory.mktemp("runs") / "good"
    write_run(
        out,
        maze=maze,
        config=config,
        seed=0,
        weights=trainer.weights(0),
        history=[],
        train_stats={"env_steps": 0, "updates": 0, "wall_seconds": 0.0, "steps_per_second": 0.0},
        plot=False,
    )
    return out


def damaged_copy(good_run, tmp_path, damage: str):
    run = tmp_path / f"run-{damage}"
    shutil.copytree(good_run, run)
    if damage == "truncated model.pt":
        (run / "model.pt").write_bytes((good_run / "model.pt").read_bytes()[:300])
    elif damage == "wrong format version":
        (run / "run.yaml").write_text(
            (good_run / "run.yaml").read_text().replace("ddqna-run/1", "ddqna-run/9")
        )
    elif damage == "missing model.pt":
        (run / "model.pt").unlink()
    elif damage == "missing run.yaml":
        (run / "run.yaml").unlink()
    elif damage == "network for other observations":
        (run / "run.yaml").write_text(
            (good_run / "run.yaml").read_text().replace("obs: position", "obs: local")
        )
    return run


@pytest.mark.parametrize(
    "damage, expected",
    [
        ("truncated model.pt", "model.pt: damaged or truncated"),
        ("wrong format version", "format is 'ddqna-run/9'"),
        ("missing model.pt", "model.pt: missing"),
        ("missing run.yaml", "run.yaml: missing"),
        ("network for other observations", "inputs"),
    ],
)
def test_corrupt_run_opens_a_dialog_not_a_crash(game, good_run, tmp_path, damage, expected):
    from app.scenes.menu import MenuScene
    from app.ui.dialogs import ChoiceDialog

    run = damaged_copy(good_run, tmp_path, damage)
    menu = open_scene(game, MenuScene(game))
    click(game, button_with_text(menu, "Open run…"))
    pick_in_dialog(game, run)
    game.run_frames(2)
    assert game.scene is menu and game.running
    assert isinstance(game.modal, ChoiceDialog) and len(game.modal.buttons) == 1
    assert expected in game.modal.text_block.html_text and game.message == ""  # said once
    # the window is modal: a key for the menu does nothing until it is dismissed
    press(game, pygame.K_b, frames=2)
    assert game.scene is menu
    click(game, game.modal.dismiss_button, frames=3)
    assert game.modal is None
    press(game, pygame.K_b, frames=3)
    assert game.scene.name == "editor"


def test_the_good_run_opens(game, good_run):
    from app.scenes.menu import MenuScene
    from app.scenes.replay import ReplayScene

    menu = open_scene(game, MenuScene(game))
    menu.open_run_path(good_run)
    game.run_frames(2)
    assert isinstance(game.scene, ReplayScene) and game.modal is None


def test_run_for_another_maze_size_gives_a_dialog(game, good_run):
    """A position-observation run cannot drive a maze of another size: the editor's "Test run…"
    and the replay's "Editor maze" say so in a dialog and stay where they are."""
    from app.scenes.editor import EditorScene
    from app.scenes.replay import ReplayScene
    from app.ui.dialogs import ChoiceDialog
    from sim.generate import generate_maze

    trained = Maze.load(PAPER / "env-01.yaml")
    other = generate_maze(trained.rows - 1, trained.cols + 2, n_dynamic=1, seed=4, name="other-size")
    editor = open_scene(game, EditorScene(game, other))
    click(game, button_with_text(editor, "Test run…"))
    pick_in_dialog(game, good_run)
    game.run_frames(2)
    size = f"{trained.rows}x{trained.cols}"
    assert game.scene is editor and isinstance(game.modal, ChoiceDialog) and len(game.modal.buttons) == 1
    assert (
        size in game.modal.text_block.html_text
        and f"{other.rows}x{other.cols}" in game.modal.text_block.html_text
    )
    press(game, pygame.K_ESCAPE, frames=2)
    assert game.modal is None
    replay = open_scene(game, ReplayScene(game, good_run))
    press(game, pygame.K_m, frames=2)
    assert (
        isinstance(game.modal, ChoiceDialog)
        and len(game.modal.buttons) == 1
        and size in game.modal.text_block.html_text
    )
    assert replay.on_own_maze and game.scene is replay
