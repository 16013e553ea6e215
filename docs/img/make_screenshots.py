"""Re-make the README's screenshots from the app itself (the real scenes, SDL's dummy driver).

    .venv/bin/python docs/img/make_screenshots.py

Trains DDQNA on env-01 (2000 episodes, walls ending an episode) with a greedy test every 25, so the train
view shows the training and the test goal rate apart; then the editor, the replay of the
saved run's test episodes, and the train view at 2x on a 1280 x 800 window.
"""

from __future__ import annotations

import os
import sys
import tempfile
from pathlib import Path

os.environ["SDL_VIDEODRIVER"] = "dummy"
os.environ["SDL_AUDIODRIVER"] = "dummy"
ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

import pygame  # noqa: E402
import torch  # noqa: E402

from agents.learning.config import AgentConfig  # noqa: E402
from app.core.game import Game  # noqa: E402
from sim.maze import Maze  # noqa: E402

OUT = Path(__file__).resolve().parent
EPISODES = 2000
#: Walls end an episode here (``blocked_move: collide``), so 2000 episodes train in minutes.
BLOCKED_MOVE = "collide"


def shoot(game: Game, name: str, frames: int = 3) -> None:
    """Draw ``frames`` frames and save the window as ``docs/img/<name>.png``."""
    game.run_frames(frames)
    pygame.image.save(game.screen, str(OUT / f"{name}.png"))
    print("wrote", OUT / f"{name}.png")


def main() -> None:
    """Every screenshot of the README."""
    torch.set_num_threads(1)
    maze = Maze.load(ROOT / "saves" / "mazes" / "paper" / "env-01.yaml")
    runs = Path(tempfile.mkdtemp())
    game = Game(size=(1280, 800), autosave_dir=None)
    game.runs_dir = runs
    game.open_scene("menu")
    game.run_frames(2)
    editor = game.open_scene("editor", maze=maze)
    game.run_frames(2)
    editor.hover = (3, 4)
    shoot(game, "editor")
    train = game.open_scene(
        "train", maze=maze, config=AgentConfig.for_algo("ddqna", episodes=EPISODES, blocked_move=BLOCKED_MOVE)
    )
    game.run_frames(2)
    c = train.controller
    c.eval_every = 25
    c.restart(config=c.config)
    while not c.finished:
        c.step_once()
        if c.episodes_done == EPISODES - 1 and c.run.env.steps == 3:
            break  # stop mid-episode, so the view shows an agent on its way
    c.finish_evaluation()
    train.toggle("q")
    train.compute_q()
    train.hover = (4, 5)
    shoot(game, "train")
    game.set_ui_scale(2.0)
    shoot(game, "train-2x")
    game.set_ui_scale(1.0)
    while not c.finished:
        c.step_once()
    out = train.save_run()
    replay = game.open_scene("replay", run_dir=out)
    game.run_frames(2)
    replay.entries["episodes"].set_text("20")
    replay.run_tests()
    replay.wait_for_tests(600)
    game.run_frames(2)
    replay.select(0)
    replay.seek(max(replay.length // 2, 1))
    replay.playing = False
    shoot(game, "replay")
    game.shutdown()


if __name__ == "__main__":
    main()
