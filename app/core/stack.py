"""``SceneStack``: the scene half of ``Game``: the stack of scenes and the changes queued to it.

Scene changes asked for inside a frame (a button's ``command=`` runs inside
``UIManager.update``) are applied after it, so no widget is killed while it is being updated.
Scenes are named, not imported (``SCENES``): a scene opens another by name, so neither the
game nor any scene module imports a scene module. What ``SceneStack`` needs of the game is
``SceneStackNeeds``.
"""

from __future__ import annotations

import importlib
from pathlib import Path
from typing import Callable, Protocol

import pygame

from agents.errors import AgentError
from app.autosave import Autosaver
from app.core.overlays import Canvas, draw_busy
from app.ui.dialogs import app_wording
from sim.maze import MazeError

#: Where each scene lives; scenes ask for one another by name (``Game.open_scene``), so no
#: scene module imports another.
SCENES = {
    "menu": ("app.scenes.menu", "MenuScene"),
    "editor": ("app.scenes.editor", "EditorScene"),
    "train": ("app.scenes.train", "TrainScene"),
    "replay": ("app.scenes.replay", "ReplayScene"),
}
#: What the window says while a slow scene is built (torch and the network load in seconds).
BUSY_TEXT = {
    "train": "Preparing the training: loading the network…",
    "replay": "Opening the run…",
}


class SceneStackNeeds(Protocol):
    """What ``SceneStack`` needs of the class it is mixed into (``Game``; the app's host test checks
    that a game has all of it and that the mixin uses nothing else)."""

    #: the scenes, the top one last, and the changes to apply after the frame
    scenes: list
    _pending: list[Callable[[], None]]
    #: None only while a test builds scenes without a window
    screen: pygame.Surface | None
    autosave: Autosaver | None
    #: set by "Quit without saving": the training is not autosaved on the way out
    discard_training: bool

    @property
    def canvas(self) -> Canvas: ...

    def close_dialog(self) -> None: ...

    def show_message(self, text: str, title: str = "Problem", error: bool = True) -> None: ...

    def notify(self, text: str, seconds: float = 5.0, error: bool = False) -> None: ...


class SceneStack:
    """The scenes of ``Game``."""

    @property
    def scene(self: SceneStackNeeds):
        """The scene on top of the stack (or ``None``)."""
        return self.scenes[-1] if self.scenes else None

    def push(self: SceneStackNeeds, scene) -> None:
        """Open ``scene`` on top (applied after the current frame's event/UI processing)."""
        self._pending.append(lambda: self._push(scene))

    def pop(self: SceneStackNeeds) -> None:
        """Go back to the scene below (never pops the last one)."""
        self._pending.append(self._pop)

    def replace(self: SceneStackNeeds, scene) -> None:
        """Swap the top scene for ``scene``."""
        self._pending.append(lambda: self._replace(scene))

    def make_scene(self: SceneStackNeeds, name: str, **kwargs):
        """A new scene of kind ``name`` (``SCENES``) built with ``kwargs``; its errors propagate.
        A scene that takes seconds to build (``BUSY_TEXT``) says so on screen first."""
        if name in BUSY_TEXT and self.screen is not None:
            draw_busy(self.canvas, BUSY_TEXT[name])
        module, cls = SCENES[name]
        return getattr(importlib.import_module(module), cls)(self, **kwargs)

    def open_scene(self: SceneStackNeeds, name: str, *, replace: bool = False, **kwargs):
        """Build scene ``name`` and push it (or swap it for the top one); returns it."""
        scene = self.make_scene(name, **kwargs)
        (self.replace if replace else self.push)(scene)
        return scene

    def try_open_scene(self: SceneStackNeeds, name: str, problem_title: str, **kwargs):
        """``open_scene``, but a run or maze that cannot be opened is shown in a message (returns None)."""
        try:
            return self.open_scene(name, **kwargs)
        except (AgentError, MazeError) as exc:
            self.show_message(app_wording(str(exc)), title=problem_title)
            return None

    def find_scene(self: SceneStackNeeds, name: str):
        """The topmost open scene called ``name``, or ``None``."""
        for scene in reversed(self.scenes):
            if scene.name == name:
                return scene
        return None

    def _push(self: SceneStackNeeds, scene) -> None:
        self.close_dialog()
        if self.scene is not None:
            self.scene.exit()
        self.scenes.append(scene)
        scene.enter()

    def _pop(self: SceneStackNeeds) -> None:
        if len(self.scenes) <= 1:
            return
        self.close_dialog()
        top = self.scenes.pop()
        self.autosave_scenes([top])
        top.exit()
        top.close()
        self.scene.enter()

    def _replace(self: SceneStackNeeds, scene) -> None:
        self.close_dialog()
        if self.scenes:
            top = self.scenes.pop()
            self.autosave_scenes([top])
            top.exit()
            top.close()
        self.scenes.append(scene)
        scene.enter()

    def apply_pending(self: SceneStackNeeds) -> None:
        """Apply queued scene changes in order."""
        while self._pending:
            self._pending.pop(0)()

    def autosave_scenes(self: SceneStackNeeds, scenes=None) -> list[Path]:
        """Let every scene (or ``scenes``) with an ``autosave`` method write its autosave now."""
        if self.autosave is None:
            return []
        written = []
        for scene in list(self.scenes if scenes is None else scenes):
            save = getattr(scene, "autosave", None)
            if save is None or (self.discard_training and hasattr(scene, "controller")):
                continue  # "Quit without saving" dropped the training
            try:
                path = save(self.autosave)
            except (
                Exception
            ) as exc:  # a full disk, a read-only folder, a torch error: say so, keep the session
                self.notify(
                    f"autosave failed: {getattr(exc, 'strerror', None) or exc}", seconds=8, error=True
                )
                continue
            if path is not None:
                written.append(path)
        if scenes is None:
            self.autosave.mark()
        return written
