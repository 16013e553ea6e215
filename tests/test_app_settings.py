"""Settings kept between starts (``app.core.settings``): UI scale, speed, last maze folder.

One small file of the user's, pointed into ``tmp_path`` by ``DDQNA_MAZE_LAB_SETTINGS``; the
app's real start (``app.commands.gui.run``) reads it, ``--ui-scale`` wins, a damaged file is
ignored with one line, and every change is written atomically.
"""

from __future__ import annotations

import os
import types
from pathlib import Path

import pytest
from test_app_scenes import PAPER, open_scene, press, pygame

from app.core.settings import SETTINGS_ENV, Settings, settings_path
from sim.maze import Maze


@pytest.fixture
def settings_file(tmp_path, monkeypatch) -> Path:
    path = tmp_path / "config" / "settings.yaml"
    monkeypatch.setenv(SETTINGS_ENV, str(path))
    return path


def new_game(tmp_path, settings: Settings | None = None, ui_scale: float = 1.0):
    from app.core.game import Game

    g = Game(
        size=(1280, 800), ui_scale=ui_scale, seed=0, screenshot_dir=tmp_path / "shots", settings=settings
    )
    pygame.event.clear()
    g.runs_dir = tmp_path / "runs"
    return g


def test_where_the_file_is(tmp_path, monkeypatch):
    monkeypatch.setenv(SETTINGS_ENV, str(tmp_path / "mine.yaml"))
    assert settings_path() == tmp_path / "mine.yaml"
    monkeypatch.delenv(SETTINGS_ENV)
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "xdg"))
    assert settings_path() == tmp_path / "xdg" / "ddqna-maze-lab" / "settings.yaml"
    monkeypatch.delenv("XDG_CONFIG_HOME")
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    assert settings_path() == tmp_path / "home" / ".config" / "ddqna-maze-lab" / "settings.yaml"
    root = Path(__file__).resolve().parent.parent
    assert root not in settings_path().parents  # never one of the project's tracked files


def test_scale_speed_and_folder_are_kept_for_the_next_start(tmp_path, settings_file):
    from app.scenes.editor import EditorScene
    from app.scenes.train import TrainScene
    from app.scenes.train.controller import SPEEDS

    assert not settings_file.exists()
    game = new_game(tmp_path, Settings.load())
    game.set_ui_scale(2.0)
    train = open_scene(game, TrainScene(game, Maze.load(PAPER / "env-01.yaml")))
    assert train.controller.speed == 10  # the default, with nothing remembered
    press(game, pygame.K_PLUS)
    press(game, pygame.K_PLUS)
    assert train.controller.speed == 60
    game.pop()
    editor = open_scene(game, EditorScene(game))
    folder = tmp_path / "class mazes"
    folder.mkdir()
    maze = Maze.load(PAPER / "env-02.yaml")
    maze.save(folder / "lesson.yaml")
    editor._open_file_dialog()
    game._dialog_callback(folder / "lesson.yaml")  # what picking the file in the dialog calls
    assert editor.model.name == "env-02"
    game.shutdown()
    assert not list(settings_file.parent.glob("*.tmp"))  # written by rename, no leftovers

    kept = Settings.load()
    assert kept.notice is None and kept.ui_scale == 2.0 and kept.speed == 60
    assert kept.last_folder == folder.resolve()
    game = new_game(tmp_path, kept, ui_scale=kept.ui_scale)
    assert game.ui_scale == 2.0 and game.mazes_dir == folder.resolve()
    train = open_scene(game, TrainScene(game, Maze.load(PAPER / "env-01.yaml")))
    assert train.controller.speed == 60 and train.controller.speed_index == SPEEDS.index(60)
    game.shutdown()


def test_the_fastest_speed_is_kept_too(tmp_path, settings_file):
    settings = Settings.load()
    assert settings.update(speed=None)
    assert "speed: max" in settings_file.read_text()
    kept = Settings.load()
    assert kept.has_speed and kept.speed is None


def fake_start(monkeypatch, ui_scale):
    """``gui.run`` up to the window: the Game it would open (its arguments), without a loop."""
    from app.commands import gui

    opened = {}

    class FakeGame:
        def __init__(self, **kwargs):
            opened.update(kwargs)
            self.notes = opened.setdefault("notes", [])

        def push(self, scene):
            pass

        def run(self):
            pass

        def notify(self, text, **kwargs):
            self.notes.append(text)

    monkeypatch.setattr(gui, "display_available", lambda: True)
    monkeypatch.setattr("app.core.game.Game", FakeGame)
    monkeypatch.setattr("app.scenes.menu.MenuScene", lambda game: None)
    args = types.SimpleNamespace(no_display=False, ui_scale=ui_scale, command=None)
    assert gui.run(args) == 0
    return opened


def test_the_start_reads_the_file_and_the_command_line_wins(settings_file, monkeypatch, capsys):
    Settings.load().update(ui_scale=1.5)
    opened = fake_start(monkeypatch, ui_scale=None)
    assert opened["ui_scale"] == 1.5 and opened["settings"].ui_scale == 1.5
    opened = fake_start(monkeypatch, ui_scale=2.0)
    assert opened["ui_scale"] == 2.0  # --ui-scale wins...
    assert Settings.load().ui_scale == 1.5  # ...for this start only: the file is as it was
    assert capsys.readouterr().err == ""


@pytest.mark.parametrize(
    "content, says",
    [
        (b"ui_scale: [1.5\n", "not valid YAML"),
        (b"format: ddqna-settings/1\nui_scale: 3\n", "ui_scale"),
        (b"format: ddqna-settings/1\nspeed: fast\n", "speed"),
        (b"format: ddqna-settings/1\nlast_folder: 7\n", "last_folder"),
        (b"- a list\n", "not a settings file"),
        (b"\x00\x01binary", "binary"),
        (b"ui_scale: 2\n", "format"),
        (None, "not a settings file"),  # a folder where the file should be
    ],
)
def test_a_damaged_file_is_ignored_with_one_line(settings_file, monkeypatch, capsys, content, says):
    settings_file.parent.mkdir(parents=True)
    if content is None:
        settings_file.mkdir()
    else:
        settings_file.write_bytes(content)
    settings = Settings.load()
    assert settings.values == {} and settings.notice.startswith("settings ignored: ")
    assert says in settings.notice and "\n" not in settings.notice
    opened = fake_start(monkeypatch, ui_scale=None)
    assert opened["ui_scale"] == 1.0  # the defaults
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and says in err
    assert opened["notes"] == [settings.notice]  # said in the window too
    if content is not None:  # the next change writes a good file over the damaged one
        assert settings.update(ui_scale=2.0) and Settings.load().ui_scale == 2.0


def test_a_file_that_cannot_be_written_is_a_message_not_a_crash(tmp_path, settings_file, monkeypatch):
    settings_file.parent.mkdir(parents=True)
    Settings.load().update(ui_scale=1.5)
    before = settings_file.read_bytes()
    settings = Settings.load()

    def refuse(src, dst):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "replace", refuse)
    game = new_game(tmp_path, settings)
    game.set_ui_scale(2.0)
    assert "cannot keep the settings" in game.message and game.running
    assert settings_file.read_bytes() == before  # atomic: the old file is whole
    assert not [p for p in settings_file.parent.iterdir() if p != settings_file]
    game.shutdown()


def test_a_game_without_settings_writes_nothing(tmp_path, settings_file):
    game = new_game(tmp_path)
    game.set_ui_scale(1.5)
    game.shutdown()
    assert not settings_file.exists()


def test_the_shipped_mazes_folder_is_never_the_last_folder(tmp_path, settings_file):
    """Opening a paper maze must not make a later Save as… propose the read-only shipped folder."""
    from app.scenes.editor import EditorScene

    game = new_game(tmp_path, Settings.load())
    before = game.mazes_dir
    editor = open_scene(game, EditorScene(game))
    editor._open_file_dialog()
    game._dialog_callback(PAPER / "env-02.yaml")
    assert editor.model.name == "env-02"
    assert game.mazes_dir == before and "last_folder" not in Settings.load().values
    game.shutdown()
