"""Autosaves a normal session leaves behind are restored at the next start, never "damaged".

A whole session each: train (a tiny budget) to the end, save or not, quit from the menu or
be killed, start again. A real damage is still reported, and the dialog discards it.
"""

from __future__ import annotations

import pytest
from test_app_autosave import clock, games, shut  # noqa: F401  (fixtures and helpers)
from test_app_scenes import PAPER, button_with_text, click, open_scene, press, pygame

from sim.maze import Maze

EPISODES = 3


def trace(trainer) -> list[tuple]:
    """Every step the trainer takes until its run finishes (actions, cells, sources, rewards, losses)."""
    out = []
    while results := trainer.step():
        (r,) = results
        out.append((r.action, r.cell_after, r.source, r.reward, r.episode, r.epsilon, r.loss))
    return out


def _train_to_the_end(game, episodes: int = EPISODES, family: bool = False):
    from app.scenes.menu import MenuScene
    from app.scenes.train import TrainScene

    open_scene(game, MenuScene(game))
    assert game.modal is None
    if family:
        from sim.families import parse_family

        spec = "random:6x6:count=4:seed=0"
        mazes = parse_family(spec)
        scene = TrainScene(game, mazes[0], episodes=episodes, family=mazes, family_spec=spec)
    else:
        scene = TrainScene(game, Maze.load(PAPER / "env-01.yaml"), episodes=episodes)
    train = open_scene(game, scene)
    while train.step_once():
        pass
    assert train.controller.finished and train.run.episode == episodes
    return train


def _quit_from_the_menu(game) -> None:
    press(game, pygame.K_ESCAPE, frames=3)  # train view -> menu (the training is kept)
    assert game.scene.name == "menu"
    click(game, button_with_text(game.scene, "Quit"), frames=2)
    if game.modal is not None:
        click(game, game.modal.button_labelled("Save and quit"), frames=2)
    assert not game.running
    shut(game)


def _crash(game, clock) -> None:
    """Killed after a periodic autosave: nothing written on the way out."""
    from app.autosave import AUTOSAVE_INTERVAL_S

    clock.now += AUTOSAVE_INTERVAL_S + 1
    game.run_frames(1)
    assert (game.autosave.train_dir / "checkpoint" / "checkpoint.pt").is_file()
    game.autosave = None  # the fixture's shutdown must not write the exit autosave a kill never makes


def test_finish_save_quit_start_again_asks_nothing(games, clock, tmp_path):
    game = games()
    train = _train_to_the_end(game)
    press(game, pygame.K_s, pygame.KMOD_CTRL, frames=2)
    assert train.saved_dir is not None and not train.controller.unsaved()
    _quit_from_the_menu(game)
    game = games()
    from app.scenes.menu import MenuScene

    open_scene(game, MenuScene(game))
    assert game.modal is None  # saved and done: no restore question, no damaged autosave
    assert not (tmp_path / "autosave" / "train").exists()


@pytest.mark.parametrize("family", [False, True], ids=["one-maze", "family"])
def test_a_finished_run_killed_before_saving_is_restored_and_trains_on(games, clock, family):
    from app.scenes.menu import MenuScene

    game = games()
    train = _train_to_the_end(game, family=family)
    _crash(game, clock)
    train.controller.extend(2)
    expected = trace(train.trainer)  # what "train more" does in the session that was killed
    game = games()
    open_scene(game, MenuScene(game))
    assert game.modal is not None and game.modal.window_display_title == "Restore the training", (
        game.modal and game.modal.message
    )
    assert f"{EPISODES} of {EPISODES} episodes done" in game.modal.message
    click(game, game.modal.confirm_button, frames=4)
    restored = game.scene
    assert restored.name == "train" and restored.controller.finished
    restored.controller.extend(2)
    assert trace(restored.trainer) == expected  # same network, replay, Adam and dropout draws


def test_train_more_then_quit_is_restored(games, clock):
    from app.scenes.menu import MenuScene

    game = games()
    train = _train_to_the_end(game)
    press(game, pygame.K_SPACE, frames=1)  # a finished run trains 500 more
    train.controller.playing = False
    for _ in range(15):
        train.step_once()
    steps = train.run.env_steps
    shut(game)  # the window's close box: the exit autosave holds the unfinished extension
    game = games()
    open_scene(game, MenuScene(game))
    assert game.modal.window_display_title == "Restore the training"
    assert f"of {EPISODES + train.more_episodes}" in game.modal.message
    click(game, game.modal.confirm_button, frames=4)
    assert game.scene.run.env_steps == steps and not game.scene.controller.finished


def test_quit_during_a_periodic_test_keeps_its_point(games, clock, tmp_path):
    from app.scenes.menu import MenuScene
    from app.scenes.train import TrainScene

    game = games()
    open_scene(game, MenuScene(game))
    train = open_scene(game, TrainScene(game, Maze.load(PAPER / "env-01.yaml"), episodes=6))
    c = train.controller
    c.evaluator.every = 2
    while c.episodes_done < 2:
        c.step_once()
    before = [row["episode"] for row in c.eval_rows]  # [0] when the start is tested too
    assert c.evaluator.running and 2 not in before  # the test after episode 2 has just begun
    shut(game)
    game = games()
    open_scene(game, MenuScene(game))
    click(game, game.modal.confirm_button, frames=4)
    assert [row["episode"] for row in game.scene.controller.eval_rows] == [*before, 2]


def test_a_damaged_finished_autosave_is_reported_and_discarded_in_the_dialog(games, clock, tmp_path):
    from app.scenes.menu import MenuScene

    game = games()
    _train_to_the_end(game)
    _crash(game, clock)
    checkpoint = tmp_path / "autosave" / "train" / "checkpoint" / "checkpoint.pt"
    checkpoint.write_bytes(checkpoint.read_bytes()[:500])
    game = games()
    open_scene(game, MenuScene(game))
    assert game.modal.window_display_title == "Damaged autosave"
    assert "checkpoint.pt: damaged" in game.modal.message
    assert "delete" not in game.modal.message.lower()  # no folder to find and delete by hand
    click(game, game.modal.button_labelled("Discard it"), frames=2)
    assert game.modal is None and not (tmp_path / "autosave" / "train").exists()
    shut(game)
    game = games()
    open_scene(game, MenuScene(game))
    assert game.modal is None


def test_the_checkpoint_check_names_no_folder_to_delete_in_the_app(games, clock, tmp_path):
    """A checkpoint the check refuses (an unfinished run's generators missing) reads as the app says it."""
    import json

    from app.scenes.menu import MenuScene
    from app.scenes.train import TrainScene
    from infra.tensorfile import load_tensors, save_tensors

    game = games()
    train = open_scene(game, TrainScene(game, Maze.load(PAPER / "env-01.yaml")))
    for _ in range(20):
        train.step_once()
    shut(game)
    checkpoint = tmp_path / "autosave" / "train" / "checkpoint" / "checkpoint.pt"
    with open(checkpoint, "rb") as handle:
        data = load_tensors(handle)
    meta = json.loads(data["meta"])
    meta["dropout_rngs"] = []
    data["meta"] = json.dumps(meta)
    save_tensors(checkpoint, data)
    game = games()
    open_scene(game, MenuScene(game))
    assert "dropout_rngs" in game.modal.message and "delete" not in game.modal.message.lower()
    press(game, pygame.K_ESCAPE, frames=2)  # "Keep the files": left as they are
    assert game.modal is None and checkpoint.is_file()


def test_quitting_a_training_of_no_episode_asks_nothing(games, clock):
    """Steps of a first episode that has not ended: a saved run would hold nothing to show."""
    from test_app_scenes import post

    from app.scenes.train import TrainScene

    game = games()
    train = open_scene(game, TrainScene(game, Maze.load(PAPER / "env-01.yaml")))
    press(game, pygame.K_n, frames=1)
    assert train.run.env_steps == 1 and train.run.episode == 0
    post(pygame.QUIT)
    game.run_frames(2)
    assert game.modal is None and not game.running


def test_a_restore_after_a_crash_keeps_the_test_history(games, clock):
    from test_app_classroom import drawn_texts

    from agents.learning.periodic_eval import EVAL_FIELDS
    from app.scenes.menu import MenuScene
    from app.scenes.train import TrainScene

    game = games()
    open_scene(game, MenuScene(game))
    train = open_scene(game, TrainScene(game, Maze.load(PAPER / "env-01.yaml"), episodes=20))
    c = train.controller
    c.evaluator.every = 2
    while c.episodes_done < 5:
        c.step_once()
        c.finish_evaluation()
    rows = list(c.eval_rows)
    assert [r["episode"] for r in rows if r["episode"]] == [2, 4]  # (and 0 when the start is tested)
    _crash(game, clock)
    game = games()
    open_scene(game, MenuScene(game))
    click(game, game.modal.confirm_button, frames=4)
    restored = game.scene.controller

    def fields(table):  # eval.csv's columns (a live row also keeps how each test episode ended)
        return [{k: r[k] for k in EVAL_FIELDS} for r in table]

    assert fields(restored.eval_rows) == fields(rows)  # the panel's last test and the plot's test points
    assert any("after episode 4" in text for text in drawn_texts(game))


def test_a_restore_keeps_the_speed_and_the_run_it_started_after(games, clock, tmp_path, monkeypatch):
    from agents.learning.presets import app_default
    from app.core.settings import SETTINGS_ENV, Settings
    from app.scenes.menu import MenuScene
    from app.scenes.train import TrainScene
    from app.scenes.train.controller import TrainController

    monkeypatch.setenv(SETTINGS_ENV, str(tmp_path / "settings.yaml"))
    first = TrainController(
        Maze.load(PAPER / "env-01.yaml"), config=app_default("ddqna", episodes=2), eval_every=0
    )
    while first.step_once():
        pass
    saved = first.save_run(tmp_path / "runs")
    game = games()
    game.settings = Settings.load()
    after = TrainController.after(Maze.load(PAPER / "env-02.yaml"), saved, 40)
    train = open_scene(game, TrainScene(game, controller=after))
    train.set_speed(train.controller.speed_index + 2)  # 10 -> 60 steps a second
    for _ in range(30):
        train.step_once()
    _crash(game, clock)
    game = games()
    game.settings = Settings.load()
    open_scene(game, MenuScene(game))
    click(game, game.modal.confirm_button, frames=4)
    restored = game.scene
    assert restored.controller.speed == 60  # not back to 10
    assert restored.run.started_from == saved.name  # and saved again as started after it
