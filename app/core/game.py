"""``Game``: the app's one event loop, one pygame-gui ``UIManager`` and a stack of scenes.

``Game.tick(dt)`` is one frame: events (global keys first, then the UI, then the scene;
``app.core.events``), the scene's fixed-step update, the UI update, drawing. ``run()`` paces
frames with a real clock; ``run_frames(n)`` runs n frames with a fixed ``dt`` and no clock
(tests, the GUI benchmark). The window (``app.core.window``), the scene stack
(``app.core.stack``) and the modal windows (``app.core.modals``) are the halves it is made of.
"""

from __future__ import annotations

import os
import random
from pathlib import Path
from typing import Callable

os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

import pygame  # noqa: E402
import pygame_gui  # noqa: E402
from pygame_gui.elements import UITextEntryLine, UIWindow  # noqa: E402
from pygame_gui.windows import UIFileDialog  # noqa: E402

from app import data_root, project_root  # noqa: E402
from app.autosave import Autosaver  # noqa: E402
from app.core.events import EventRouter  # noqa: E402
from app.core.help import draw_help, help_sections  # noqa: E402
from app.core.modals import ModalHost  # noqa: E402
from app.core.overlays import draw_message_line  # noqa: E402
from app.core.settings import Settings  # noqa: E402
from app.core.stack import SceneStack  # noqa: E402
from app.core.window import UI_SCALES, WindowHost  # noqa: E402
from app.ui.dialogs import ChoiceDialog  # noqa: E402
from app.ui.maze_view import MazeRenderer  # noqa: E402
from app.ui.text import TextCache  # noqa: E402
from app.ui.theme import BG, build_theme  # noqa: E402

FPS = 60
#: Longest frame the simulation accepts; a stall (dragging the window, a breakpoint) is not replayed.
MAX_DT = 0.1


class Game(EventRouter, SceneStack, WindowHost, ModalHost):
    """The application: window, UI manager, scene stack, loop."""

    def __init__(
        self,
        size: tuple[int, int] = (1280, 800),
        ui_scale: float = 1.0,
        seed: int | None = None,
        screenshot_dir: str | os.PathLike | None = None,
        autosave_dir: str | os.PathLike | None = None,
        settings: Settings | None = None,
    ):
        """``autosave_dir`` turns autosave on (the app passes ``saves/autosave``; tests a temporary folder);
        ``settings`` (``app.core.settings``) are kept between starts (None: nothing is remembered)."""
        pygame.display.init()
        pygame.font.init()
        self.ui_scale = float(ui_scale) if ui_scale in UI_SCALES else 1.0
        self.windowed_size = self._at_least_minimum(size)
        self.fullscreen = False
        self.screen = pygame.display.set_mode(self.windowed_size, pygame.RESIZABLE)
        pygame.display.set_caption("DDQNA Maze Lab")
        self._hold_minimum_size()
        self.manager = pygame_gui.UIManager(
            self.screen.get_size(), build_theme(self.ui_scale), enable_live_theme_updates=False
        )
        self._preloaded: set[tuple] = set()
        self._preload_fonts()
        self.text = TextCache()
        self.renderer = MazeRenderer()
        self.rng = random.Random(seed)
        self.scenes: list = []
        self._pending: list[Callable[[], None]] = []
        self.running = True
        self.help_visible = False
        #: The page of the F1 help on screen (``app.core.help``) and the layout last drawn.
        self.help_page = 0
        self.help_drawn = None
        self._toast: tuple[str, float, bool] = ("", 0.0, False)
        self.frame = 0
        self._shot_requested = False
        self.clock = pygame.time.Clock()
        self.screenshot_dir = (
            Path(screenshot_dir) if screenshot_dir else project_root() / "saves" / "screenshots"
        )
        self.dialog: UIFileDialog | None = None
        self._dialog_callback: Callable[[Path], None] | None = None
        self.last_screenshot: Path | None = None
        #: Where file dialogs start and Ctrl+S writes runs (tests point these at a temporary folder).
        self.mazes_dir = data_root() / "saves" / "mazes"
        self.runs_dir = project_root() / "saves" / "runs"
        #: The settings file (UI scale, speed, last maze folder); None keeps nothing.
        self.settings = settings
        if settings is not None and settings.last_folder is not None:
            self.mazes_dir = settings.last_folder
        #: Autosave of the editor's maze and the training in progress (``None``: off).
        self.autosave: Autosaver | None = Autosaver(autosave_dir) if autosave_dir else None
        #: The open message or question window (modal), and the ones waiting behind it.
        self.modal: ChoiceDialog | None = None
        self._modal_queue: list[Callable[[], ChoiceDialog]] = []
        #: The training of a train scene left with Back: the editor's Train offers to continue it.
        self.kept_training = None
        #: Extra windows a scene opens (settings, generate form): closed on a scene change or resize.
        self.windows: list[UIWindow] = []
        #: Set by "Quit without saving": the training is not autosaved on the way out.
        self.discard_training = False

    def notify(self, text: str, seconds: float = 5.0, error: bool = False) -> None:
        """A one-line message at the bottom of the window."""
        self._toast = (text, seconds, error)

    @property
    def message(self) -> str:
        """The message shown now ('' when none)."""
        return self._toast[0] if self._toast[1] > 0 else ""

    def typing(self) -> bool:
        """True while a text entry has the keyboard focus (keys then belong to it)."""
        return any(isinstance(e, UITextEntryLine) for e in self.manager.get_focus_set() or ())

    def remember(self, **changes) -> None:
        """Keep settings for the next start (``app.core.settings.Settings.update``); a file that
        cannot be written is said once in the message line, never raised."""
        if self.settings is not None and not self.settings.update(**changes):
            self.notify(self.settings.notice, seconds=8, error=True)

    def quit(self) -> None:
        """Stop the loop after this frame."""
        self.running = False

    # ------------------------------------------------------------------ the loop
    def tick(self, dt: float) -> None:
        """One frame: events, update, draw."""
        dt = min(max(float(dt), 0.0), MAX_DT)
        self._shot_requested = False
        self.apply_pending()
        for event in pygame.event.get():
            self.handle_event(event)
            if not self.running:
                return
        if self.scene is not None:
            self.scene.update(dt)
        if self.autosave is not None and self.autosave.due():
            self.autosave_scenes()
        self.manager.update(dt)
        self.apply_pending()
        if self._toast[1] > 0:
            self._toast = (self._toast[0], self._toast[1] - dt, self._toast[2])
        self.draw()
        if self._shot_requested:
            self.screenshot()
        pygame.display.flip()
        self.frame += 1

    def draw(self) -> None:
        """Draw the scene, the widgets, the message line and the help overlay."""
        self.screen.fill(BG)
        if self.scene is not None:
            self.scene.draw(self.screen)
        self.manager.draw_ui(self.screen)
        if self._toast[1] > 0 and self._toast[0]:
            draw_message_line(self.canvas, *self._toast[::2])
        if self.help_visible:
            self.help_drawn = draw_help(self.canvas, help_sections(self.scene), self.help_page)

    def run(self) -> None:
        """The real loop at up to 60 frames per second, until the window closes."""
        try:
            while self.running:
                dt = self.clock.tick(FPS) / 1000.0
                self.tick(dt)
        finally:
            self.shutdown()

    def run_frames(self, n: int, dt: float = 1.0 / FPS) -> None:
        """``n`` frames with a fixed ``dt`` and no clock (tests)."""
        for _ in range(n):
            if not self.running:
                break
            self.tick(dt)

    def shutdown(self) -> None:
        """Autosave, close every scene and pygame."""
        self.close_dialog()
        self.autosave_scenes()
        while self.scenes:
            scene = self.scenes.pop()
            scene.exit()
            scene.close()
        pygame.display.quit()
