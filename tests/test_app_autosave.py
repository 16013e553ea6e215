"""Autosave: the editor's maze and the training in progress, restored on start.

Driven through the real loop like ``test_app_scenes``; the autosave clock is faked, so the
60 s interval passes in one frame.
"""

from __future__ import annotations

import json
import re
import shutil

import numpy as np
import pytest
import torch
from test_app_scenes import PAPER, centre, click, drag, open_scene, press, pygame  # noqa: F401  (helpers)

from agents.runs.folder import read_run_yaml, run_fingerprint  # noqa: E402
from sim.maze import Maze  # noqa: E402


class FakeClock:
    """Seconds that pass only when a test says so."""

    def __init__(self):
        self.now = 1000.0

    def __call__(self) -> float:
        return self.now


def new_game(tmp_path, clock: FakeClock):
    """A headless game autosaving to ``tmp_path/autosave`` on the fake clock; its other files go to tmp_path."""
    import torch

    torch.set_num_threads(1)
    from app.core.game import Game

    g = Game(size=(1280, 800), seed=0, screenshot_dir=tmp_path / "shots", autosave_dir=tmp_path / "autosave")
    g.autosave.clock = clock
    g.autosave.last = clock()
    pygame.event.clear()
    g.mazes_dir = tmp_path / "mazes"
    g.mazes_dir.mkdir(exist_ok=True)
    g.runs_dir = tmp_path / "runs"
    g.runs_dir.mkdir(exist_ok=True)
    return g


@pytest.fixture
def clock():
    return FakeClock()


@pytest.fixture
def games(tmp_path, clock):
    """``games()`` starts a game (a new start of the app); every one is shut down at the end."""
    started = []

    def start():
        g = new_game(tmp_path, clock)
        started.append(g)
        return g

    yield start
    for g in started:
        if g.scenes:  # not shut yet
            g.shutdown()


def shut(game) -> None:
    """Quit the app as the window's close box does (the exit autosave runs)."""
    game.shutdown()


def trace(trainer, n: int) -> list[tuple]:
    """What the trainer does in its next ``n`` steps (actions, cells, sources, rewards)."""
    out = []
    for _ in range(n):
        (r,) = trainer.step()
        out.append((r.action, r.cell_after, r.source, r.reward, r.episode, r.epsilon))
    return out


def test_editor_maze_is_autosaved_after_the_interval(games, clock, tmp_path):
    from app.autosave import AUTOSAVE_INTERVAL_S
    from app.scenes.editor import EditorScene

    game = games()
    scene = open_scene(game, EditorScene(game, Maze.load(PAPER / "env-01.yaml"), PAPER / "env-01.yaml"))
    target = tmp_path / "autosave" / "maze.yaml"
    clock.now += AUTOSAVE_INTERVAL_S + 1
    game.run_frames(1)
    assert not target.exists()  # opened from a file and not edited: nothing to keep
    free = [
        (r, c)
        for r in range(2, scene.model.rows)
        for c in range(scene.model.cols)
        if not scene.model.walls[r, c]
        and (r, c) not in scene.model.obstacles
        and (r, c) not in (scene.model.start, scene.model.goal)
    ]
    drag(game, [centre(scene, free[0]), centre(scene, free[0])])
    assert scene.model.walls[free[0]] and scene.status_problem is None
    clock.now += AUTOSAVE_INTERVAL_S - 1
    game.run_frames(1)
    assert not target.exists()  # not yet
    clock.now += 2
    game.run_frames(1)
    assert target.is_file()
    assert Maze.load(target) == scene.model.to_maze()
    # unchanged: no new write; an invalid maze keeps the last valid autosave
    stamp = target.stat().st_mtime_ns
    clock.now += AUTOSAVE_INTERVAL_S + 1
    game.run_frames(1)
    assert target.stat().st_mtime_ns == stamp
    valid = scene.model.to_maze()
    scene.model.begin()
    scene.model.place_obstacle(free[1], "patrol")  # a patrol without waypoints is invalid
    scene.model.end()
    scene._revalidate()
    assert scene.status_problem
    clock.now += AUTOSAVE_INTERVAL_S + 1
    game.run_frames(1)
    assert Maze.load(target) == valid


def test_training_is_restored_and_continues_exactly(games, clock, tmp_path):
    from app.autosave import AUTOSAVE_INTERVAL_S
    from app.scenes.menu import MenuScene
    from app.scenes.train import TrainScene
    from app.ui.dialogs import ChoiceDialog

    game = games()
    open_scene(game, MenuScene(game))
    assert game.modal is None  # nothing to restore
    train = open_scene(game, TrainScene(game, Maze.load(PAPER / "env-01.yaml")))
    train.set_p(0.35)
    for _ in range(400):
        train.step_once()
    state = train.run
    assert state.episode >= 2 and state.epsilon < 1.0
    clock.now += AUTOSAVE_INTERVAL_S + 1
    game.run_frames(1)
    folder = tmp_path / "autosave" / "train"
    assert (
        (folder / "run.yaml").is_file()
        and (folder / "model.pt").is_file()
        and (folder / "checkpoint" / "checkpoint.pt").is_file()
    )
    assert (
        not (tmp_path / "autosave" / "train.partial").exists()
        and not (tmp_path / "autosave" / "train.old").exists()
    )
    meta = json.loads(torch.load(folder / "checkpoint" / "checkpoint.pt", weights_only=True)["meta"])
    config, maze, seed = read_run_yaml(folder)  # checked against run.yaml, as train --resume checks
    assert meta["fingerprints"] == [run_fingerprint(maze, config, seed)]
    assert meta["wall_seconds"] == [train.controller.train_seconds] and meta["wall_seconds"][0] > 0
    for _ in range(37):  # the exit autosave must hold these too (mid-episode)
        train.step_once()
    episode, epsilon, steps, history = state.episode, state.epsilon, state.env_steps, list(state.history)
    shut(game)
    expected = trace(train.trainer, 60)  # the old trainer carries on...

    game = games()  # ...and so must the restored one, after a new start
    menu = open_scene(game, MenuScene(game))
    assert isinstance(game.modal, ChoiceDialog) and len(game.modal.buttons) == 2
    assert "DDQNA classroom on env-01" in game.modal.confirmation_text.html_text
    click(game, game.modal.confirm_button, frames=4)
    restored = game.scene
    assert isinstance(restored, TrainScene) and restored is not train and game.modal is None
    assert game.scenes[0] is menu
    r = restored.run
    assert (r.episode, r.epsilon, r.env_steps, r.guidance_p) == (episode, epsilon, steps, 0.35)
    assert r.history == history and len(restored.rewards) == len(history)
    assert trace(restored.trainer, 60) == expected
    # the restored training autosaves on: a second restore offers the newer state
    assert not restored.playing
    restored.step_once()
    shut(game)
    game = games()
    open_scene(game, MenuScene(game))
    assert f"{r.env_steps} steps" in game.modal.confirmation_text.html_text


def test_both_offers_accept_and_decline(games, clock, tmp_path):
    from app.scenes.editor import EditorScene
    from app.scenes.menu import MenuScene
    from app.scenes.train import TrainScene

    def make_autosaves():
        shutil.rmtree(tmp_path / "autosave", ignore_errors=True)
        game = games()
        open_scene(game, MenuScene(game))
        scene = open_scene(game, EditorScene(game))  # blank
        drag(game, [centre(scene, (4, 2)), centre(scene, (4, 8))])
        edited = scene.model.to_maze()
        press(game, pygame.K_t, frames=3)
        train = game.scene
        assert isinstance(train, TrainScene)
        for _ in range(20):
            train.step_once()
        shut(game)  # exit: both autosaved
        assert Maze.load(tmp_path / "autosave" / "maze.yaml") == edited
        return edited

    # one question for both; "Restore both": menu -> editor with the maze -> train with the training
    edited = make_autosaves()
    game = games()
    open_scene(game, MenuScene(game))
    assert game.modal.window_display_title == "Restore your work"
    assert "blank-12x12" in game.modal.message and "episode" in game.modal.message
    click(game, game.modal.button_labelled("Restore both"), frames=4)
    assert game.modal is None
    assert [s.name for s in game.scenes] == ["menu", "editor", "train"]
    assert game.scenes[1].model.to_maze() == edited
    assert game.scene.run.env_steps == 20 and game.scene.maze == edited
    shut(game)
    # one of the two: the other is declined, so the next start does not offer it
    for choice, scenes, declined in (
        ("Only the maze", ["menu", "editor"], "train"),
        ("Only the training", ["menu", "train"], "maze"),
    ):
        make_autosaves()
        game = games()
        open_scene(game, MenuScene(game))
        click(game, game.modal.button_labelled(choice), frames=4)
        assert game.modal is None and [s.name for s in game.scenes] == scenes, choice
        assert game.autosave.was_declined(declined) and not game.autosave.was_declined(
            "maze" if declined == "train" else "train"
        )
        shut(game)
    # decline both (Esc answers "Neither"): the menu stays, the files stay, and the same
    # autosaves are not offered again at the next start
    make_autosaves()
    game = games()
    menu = open_scene(game, MenuScene(game))
    press(game, pygame.K_ESCAPE, frames=3)
    assert game.modal is None and game.scene is menu
    assert (tmp_path / "autosave" / "maze.yaml").is_file() and (
        tmp_path / "autosave" / "train" / "run.yaml"
    ).is_file()
    shut(game)
    game = games()
    open_scene(game, MenuScene(game))
    assert game.modal is None


def _make_train_autosave(games, clock):
    from app.scenes.train import TrainScene

    game = games()
    train = open_scene(game, TrainScene(game, Maze.load(PAPER / "env-01.yaml")))
    for _ in range(50):
        train.step_once()
    shut(game)


@pytest.mark.parametrize(
    "damage",
    [
        "maze-garbage",
        "maze-invalid",
        "checkpoint-truncated",
        "checkpoint-missing",
        "run-format",
        "checkpoint-other-run",
        "run-yaml-garbage",
    ],
)
def test_damaged_autosave_gives_a_message(games, clock, tmp_path, damage):
    from app.scenes.menu import MenuScene
    from app.ui.dialogs import ChoiceDialog

    folder = tmp_path / "autosave"
    _make_train_autosave(games, clock)
    train = folder / "train"
    checkpoint = train / "checkpoint" / "checkpoint.pt"
    expect = {
        "maze-garbage": "not valid YAML",
        "maze-invalid": "no goal",
        "checkpoint-truncated": "checkpoint.pt: damaged",
        "checkpoint-missing": "no checkpoint",
        "run-format": "format",
        "checkpoint-other-run": "run.yaml holds now (edited after training began); restore run.yaml",
        "run-yaml-garbage": "run.yaml",
    }[damage]
    if damage == "maze-garbage":
        (folder / "maze.yaml").write_bytes(b"format: [\x01\x02 :\n  - '")
    elif damage == "maze-invalid":
        (folder / "maze.yaml").write_text("format: ddqna-maze/1\ngrid:\n  - 'S..'\n  - '...'\n  - '...'\n")
    elif damage == "checkpoint-truncated":
        checkpoint.write_bytes(checkpoint.read_bytes()[:500])
    elif damage == "checkpoint-missing":
        checkpoint.unlink()
    elif damage == "run-format":
        (train / "run.yaml").write_text(
            (train / "run.yaml").read_text().replace("ddqna-run/1", "ddqna-run/7")
        )
    elif damage == "checkpoint-other-run":  # same seed and format, another network width
        text = (train / "run.yaml").read_text()
        assert re.search(r"\bhidden: \d+", text)
        (train / "run.yaml").write_text(re.sub(r"\bhidden: \d+", "hidden: 7", text))
    elif damage == "run-yaml-garbage":
        (train / "run.yaml").write_bytes(b"\xff\xfe{{{")
    before = {p: p.read_bytes() for p in folder.rglob("*") if p.is_file()}

    game = games()
    menu = open_scene(game, MenuScene(game))
    assert game.scene is menu
    assert isinstance(game.modal, ChoiceDialog), damage
    assert [b.text for b in game.modal.buttons] == ["Discard it", "Keep the files"]
    assert expect in game.modal.text_block.html_text and "cannot be restored" in game.modal.message
    press(game, pygame.K_ESCAPE, frames=3)  # keep the files; a healthy autosave is still offered
    if damage.startswith("maze"):
        assert isinstance(game.modal, ChoiceDialog) and len(game.modal.buttons) == 2
        click(game, game.modal.confirm_button, frames=4)
        assert game.scene.name == "train"
    else:
        assert game.modal is None and game.scene is menu
    assert {p: p.read_bytes() for p in folder.rglob("*") if p.is_file()} == before  # left as they were


def test_a_save_that_died_between_its_renames_is_still_offered(games, clock, tmp_path):
    from app.scenes.menu import MenuScene

    folder = tmp_path / "autosave"
    _make_train_autosave(games, clock)
    (folder / "train").rename(folder / "train.old")
    (folder / "train.partial").mkdir()
    (folder / "train.partial" / "run.yaml").write_text("half")
    game = games()
    open_scene(game, MenuScene(game))
    assert "Continue the training" in game.modal.confirmation_text.html_text
    click(game, game.modal.confirm_button, frames=4)
    assert game.scene.name == "train" and game.scene.run.env_steps == 50


def test_autosave_failure_is_a_message_not_a_crash(games, clock, tmp_path):
    from app.autosave import AUTOSAVE_INTERVAL_S
    from app.scenes.editor import EditorScene

    game = games()
    scene = open_scene(game, EditorScene(game))
    drag(game, [centre(scene, (4, 2)), centre(scene, (4, 4))])
    (tmp_path / "autosave").write_text("a file where the folder should be")
    clock.now += AUTOSAVE_INTERVAL_S + 1
    game.run_frames(1)
    assert "autosave failed" in game.message and game.running
    shutil.os.remove(tmp_path / "autosave")
    clock.now += AUTOSAVE_INTERVAL_S + 1
    game.run_frames(1)
    assert np.array_equal(Maze.load(tmp_path / "autosave" / "maze.yaml").walls, scene.model.walls)


def test_a_training_autosave_resumes_from_the_command_line(games, clock, tmp_path):
    """The autosave is a run folder with a checkpoint: ``train --resume`` continues it from the
    checkpoint (its model.pt and train.json, written mid-training, made it look finished)."""
    from inprocess import run_main

    from app.scenes.train import TrainScene

    game = games()
    train = open_scene(game, TrainScene(game, Maze.load(PAPER / "env-01.yaml"), episodes=12))
    for _ in range(50):
        train.step_once()
    shut(game)
    folder = tmp_path / "copy"
    shutil.copytree(tmp_path / "autosave" / "train", folder)
    saved = json.loads((folder / "train.json").read_text())
    assert 0 < saved["episodes"] < 12
    done = run_main("train", "--resume", str(folder), "--quiet", "--test-episodes", "2")
    assert done.returncode == 0, done.stderr
    trained = json.loads((folder / "train.json").read_text())
    assert trained["episodes"] == 12 and trained["resumed"] is True
    assert trained["wall_seconds"] > saved["wall_seconds"]  # the app's seconds count too
    assert (folder / "test.json").is_file()
