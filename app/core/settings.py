"""What the app remembers between starts: the UI scale, the training speed, the last maze folder.

One small YAML file of the user's, outside the project (nothing of it is tracked in git):
``$DDQNA_MAZE_LAB_SETTINGS`` when set (tests point it into a temporary folder), else
``$XDG_CONFIG_HOME/ddqna-maze-lab/settings.yaml``, else ``~/.config/ddqna-maze-lab/settings.yaml``.
It is read once at start (``--ui-scale`` on the command line wins over it) and written
atomically whenever one of the three changes, so a crash keeps what was chosen before it. A
file that cannot be read or does not hold these settings is ignored with one line saying so
(the app starts with its defaults, and the next change writes a good file over it).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from infra.fileio import atomic_write_text
from infra.yamlsafe import YamlFileError, read_yaml

#: The environment variable naming the settings file itself.
SETTINGS_ENV = "DDQNA_MAZE_LAB_SETTINGS"
APP_FOLDER = "ddqna-maze-lab"
SETTINGS_NAME = "settings.yaml"
SETTINGS_FORMAT = "ddqna-settings/1"
#: A settings file is a few lines; anything larger is not one.
MAX_BYTES = 16 * 1024
UI_SCALES = (1.0, 1.5, 2.0)
#: The train view's speeds in steps per second; "max" is as fast as the computer can.
SPEED_WORDS = {None: "max"}


def settings_path() -> Path:
    """Where the settings file is (see the module docstring)."""
    named = os.environ.get(SETTINGS_ENV)
    if named:
        return Path(named).expanduser()
    base = os.environ.get("XDG_CONFIG_HOME")
    root = Path(base).expanduser() if base and Path(base).is_absolute() else Path.home() / ".config"
    return root / APP_FOLDER / SETTINGS_NAME


class SettingsError(ValueError):
    """A settings file that is not one; one line naming the file and what is wrong."""


def _speed(value: Any, path: Path) -> int | None:
    """A speed in steps a second, or None for "max" (the train view picks its nearest speed)."""
    if value == "max":
        return None
    if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= 1_000_000:
        raise SettingsError(f"{path}: speed: {value!r} is not a number of steps a second or max")
    return value


def _parse(data: Any, path: Path) -> dict[str, Any]:
    """The settings in ``data`` (a parsed file), checked; ``SettingsError`` for anything else."""
    if not isinstance(data, dict):
        raise SettingsError(f"{path}: not a settings file (a mapping of ui_scale, speed, last_folder)")
    if data.get("format") != SETTINGS_FORMAT:
        raise SettingsError(f"{path}: format: {data.get('format')!r} is not {SETTINGS_FORMAT}")
    values: dict[str, Any] = {}
    if "ui_scale" in data:
        scale = data["ui_scale"]
        if isinstance(scale, bool) or scale not in UI_SCALES:
            raise SettingsError(f"{path}: ui_scale: {scale!r} is not 1, 1.5 or 2")
        values["ui_scale"] = float(scale)
    if "speed" in data:
        values["speed"] = _speed(data["speed"], path)
    if "last_folder" in data:
        folder = data["last_folder"]
        if not isinstance(folder, str) or not folder or "\x00" in folder:
            raise SettingsError(f"{path}: last_folder: {folder!r} is not a folder's path")
        values["last_folder"] = folder
    return values


@dataclass
class Settings:
    """The remembered settings and their file; ``notice`` is the one line about a damaged file."""

    path: Path
    values: dict[str, Any] = field(default_factory=dict)
    notice: str | None = None

    @classmethod
    def load(cls, path: str | os.PathLike | None = None) -> "Settings":
        """Read the file (a missing one is no settings yet; a damaged one is ignored with ``notice``)."""
        path = Path(path) if path is not None else settings_path()
        if not path.exists() and not path.is_symlink():
            return cls(path)
        try:
            values = _parse(read_yaml(path, MAX_BYTES, "a settings file").data, path)
        except (YamlFileError, SettingsError) as exc:
            return cls(path, notice=f"settings ignored: {exc}")
        return cls(path, values)

    @property
    def ui_scale(self) -> float | None:
        """The UI scale the app last ran at (None: never changed)."""
        return self.values.get("ui_scale")

    @property
    def has_speed(self) -> bool:
        """True once a speed was chosen (None is a speed: the fastest)."""
        return "speed" in self.values

    @property
    def speed(self) -> int | None:
        """The train view's last speed in steps a second (None: as fast as possible)."""
        return self.values.get("speed")

    @property
    def last_folder(self) -> Path | None:
        """The folder of the last maze file opened or saved, when it still exists."""
        folder = self.values.get("last_folder")
        return Path(folder) if folder and Path(folder).is_dir() else None

    def text(self) -> str:
        """The file's contents: a comment, the format, the settings."""
        import yaml

        data: dict[str, Any] = {"format": SETTINGS_FORMAT}
        for key in ("ui_scale", "speed", "last_folder"):
            if key in self.values:
                value = self.values[key]
                data[key] = SPEED_WORDS.get(value, value) if key == "speed" else value
        return "# DDQNA Maze Lab remembers these between starts; safe to edit or delete.\n" + yaml.safe_dump(
            data, sort_keys=False, allow_unicode=True
        )

    def update(self, **changes: Any) -> bool:
        """Change settings (``ui_scale``, ``speed``, ``last_folder``) and write the file atomically
        when they differ; False when it cannot be written (``OSError`` is not raised: a setting
        not kept is no reason to stop a lesson)."""
        changes = {k: (str(v) if k == "last_folder" else v) for k, v in changes.items()}
        if all(k in self.values and self.values[k] == v for k, v in changes.items()):
            return True
        self.values.update(changes)
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            atomic_write_text(self.path, self.text())
        except OSError as exc:
            self.notice = f"cannot keep the settings in {self.path}: {exc.strerror or exc}"
            return False
        self.notice = None
        return True
