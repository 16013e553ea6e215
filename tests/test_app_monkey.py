"""Monkey test: 5,000 seeded random mouse and key events across every scene, no exception."""

from __future__ import annotations

import random
import shutil

import pytest
from test_app_scenes import PAPER, game, post, pygame  # noqa: F401  (fixture and helpers)

KEYS = [
    pygame.K_SPACE,
    pygame.K_n,
    pygame.K_e,
    pygame.K_a,
    pygame.K_q,
    pygame.K_t,
    pygame.K_r,
    pygame.K_v,
    pygame.K_g,
    pygame.K_p,
    pygame.K_c,
    pygame.K_o,
    pygame.K_b,
    pygame.K_1,
    pygame.K_2,
    pygame.K_3,
    pygame.K_4,
    pygame.K_5,
    pygame.K_6,
    pygame.K_LEFT,
    pygame.K_RIGHT,
    pygame.K_UP,
    pygame.K_DOWN,
    pygame.K_HOME,
    pygame.K_END,
    pygame.K_PLUS,
    pygame.K_MINUS,
    pygame.K_ESCAPE,
    pygame.K_F1,
    pygame.K_F2,
    pygame.K_z,
    pygame.K_y,
    pygame.K_s,
    pygame.K_RETURN,
    pygame.K_BACKSPACE,
    pygame.K_0,
    pygame.K_9,
    pygame.K_PERIOD,
]
MODS = [0, 0, 0, pygame.KMOD_CTRL, pygame.KMOD_SHIFT]


@pytest.mark.slow
def test_monkey_5000_events(game, tmp_path, monkeypatch):
    from app.scenes.editor import EditorScene
    from app.scenes.menu import MenuScene
    from app.scenes.replay import ReplayScene
    from app.scenes.train import TrainScene
    from sim.maze import Maze

    monkeypatch.chdir(tmp_path)
    project_saves = PAPER.parent.parent
    before = sorted(project_saves.rglob("*"))
    shutil.copy(PAPER / "env-01.yaml", game.mazes_dir / "env-01.yaml")
    maze = Maze.load(PAPER / "env-01.yaml")
    seed_train = TrainScene(game, maze)
    for _ in range(300):
        seed_train.step_once()
    run_dir = seed_train.save_run()
    assert run_dir is not None

    makers = [
        lambda: MenuScene(game),
        lambda: EditorScene(game, maze),
        lambda: TrainScene(game, maze),
        lambda: ReplayScene(game, run_dir),
    ]
    rng = random.Random(1234)
    w, h = game.size
    seen = set()
    held = None
    for i in range(5000):
        if i % 500 == 0:
            game.close_dialog()
            game.replace(makers[(i // 500) % len(makers)]())
        if not game.running:
            game.running = True  # the Quit button was hit: carry on
        w, h = game.size
        kind = rng.random()
        pos = (rng.randrange(w), rng.randrange(h))
        if kind < 0.35:
            buttons = (held == 1, False, held == 3)
            post(
                pygame.MOUSEMOTION, pos=pos, rel=(rng.randint(-30, 30), rng.randint(-30, 30)), buttons=buttons
            )
        elif kind < 0.55:
            held = rng.choice((1, 1, 3))
            post(pygame.MOUSEBUTTONDOWN, pos=pos, button=held)
        elif kind < 0.75:
            post(pygame.MOUSEBUTTONUP, pos=pos, button=held or 1)
            held = None
        elif kind < 0.78:
            post(
                pygame.MOUSEWHEEL,
                x=0,
                y=rng.choice((-1, 1)),
                flipped=False,
                precise_x=0.0,
                precise_y=float(rng.choice((-1, 1))),
            )
        else:
            key = rng.choice(KEYS)
            mod = rng.choice(MODS)
            post(pygame.KEYDOWN, key=key, mod=mod, unicode=chr(key) if 32 <= key < 127 else "", scancode=0)
            post(pygame.KEYUP, key=key, mod=mod, unicode="", scancode=0)
        if i % 4 == 3:
            game.run_frames(1)
            if game.scene is not None:
                seen.add(game.scene.name)
            for scene in game.scenes:
                if isinstance(scene, ReplayScene) and scene.testing:
                    scene.wait_for_tests()
    game.run_frames(2)
    assert seen >= {"menu", "editor", "train", "replay"}
    # the project's saves/ folder was neither written nor deleted from (the game's folders point at tmp_path)
    assert sorted(project_saves.rglob("*")) == before
