"""The train view's algorithm menu lists the registry's DQN family: picking plain DQN (added
through the registry alone) starts a DQN run, by posted events under SDL's dummy driver."""

from __future__ import annotations

import pygame_gui
import pytest
from test_app_scenes import PAPER, game, open_scene, post  # noqa: F401  (the game fixture)

from agents.learning.algorithms import names
from app.ui.wording import algo_short
from sim.maze import Maze


@pytest.mark.slow
def test_the_menu_lists_every_dqn_algorithm_and_picking_dqn_trains_dqn(game):
    from app.scenes.train.scene import TrainScene

    train = open_scene(game, TrainScene(game, Maze.load(PAPER / "env-01.yaml"), algo="ddqn", episodes=3))
    shown = train.algo_menu.options_list
    labels = [o[0] if isinstance(o, tuple) else o for o in shown]
    assert all(algo_short(a) in labels for a in names("dqn") if a != "ddqna") and "DQN" in labels
    post(pygame_gui.UI_DROP_DOWN_MENU_CHANGED, ui_element=train.algo_menu, text="DQN")
    game.run_frames(2)
    train = game.scene
    assert train.config.algo == "dqn" and (train.config.reward, train.config.guidance_p) == ("standard", 0.0)
    assert not train.controller.trainer.learner.double
    assert train.algo_menu.selected_option[0] == "DQN"
