"""The train view's keys come from one table (``app.scenes.train.keys``): each bound key does
what the F1 help says, by posted events under SDL's dummy driver."""

from __future__ import annotations

import pygame
from test_app_scenes import PAPER, game, open_scene, press  # noqa: F401  (the game fixture)

from agents.learning.config import AgentConfig
from sim.maze import Maze

SMALL = {"hidden": 16, "batch_size": 8, "learning_starts": 16}


def train_scene(game):
    from app.scenes.train import TrainScene

    config = AgentConfig.for_algo("ddqna", episodes=50, **SMALL)
    return open_scene(game, TrainScene(game, Maze.load(PAPER / "env-01.yaml"), config=config))


def test_each_key_does_what_the_help_says(game, tmp_path):
    from app.scenes.train.keys import TRAIN_KEYS, WATCH_KEYS

    train = train_scene(game)
    runs = tmp_path / "keys-runs"
    runs.mkdir()
    train.runs_dir = runs
    speed = train.controller.speed_index
    press(game, pygame.K_EQUALS, mod=pygame.KMOD_SHIFT)  # Shift+= is + on most keyboards
    press(game, pygame.K_KP_PLUS)
    assert train.controller.speed_index == speed + 2
    press(game, pygame.K_MINUS)
    assert train.controller.speed_index == speed + 1
    shown = (train.show_astar, train.show_q, train.show_trail)
    for key in (pygame.K_a, pygame.K_q, pygame.K_t):
        press(game, key)
    assert (train.show_astar, train.show_q, train.show_trail) == tuple(not v for v in shown)
    details = train.details_open
    press(game, pygame.K_d)
    assert train.details_open != details
    press(game, pygame.K_n, frames=2)
    assert train.controller.run.env_steps >= 1
    press(game, pygame.K_SPACE, mod=pygame.KMOD_CTRL)  # a Ctrl chord is not Space
    assert not train.controller.playing
    press(game, pygame.K_SPACE)
    assert train.controller.playing
    press(game, pygame.K_s)  # S alone saves nothing
    assert not any(runs.iterdir())
    press(game, pygame.K_s, mod=pygame.KMOD_CTRL, frames=2)
    assert any(runs.iterdir())
    helped = [keys for keys, _ in train.help_lines()]
    assert helped == [row.keys for row in TRAIN_KEYS.rows]
    watched = [row.keys for row in WATCH_KEYS.rows]
    assert "R" not in watched and "Ctrl+S" not in watched and watched[-1] == "No training"
