"""The app's one event loop, one pygame-gui ``UIManager`` and a stack of scenes.

``Game.tick(dt)`` is one frame: events (global keys first, then the UI, then the scene),
the scene's fixed-step update, the UI update, drawing. ``run()`` paces frames with a real
clock; ``run_frames(n)`` runs n frames with a fixed ``dt`` and no clock (tests, the GUI
benchmark). Scene changes asked for inside a frame (a button's ``command=`` runs inside
``UIManager.update``) are applied after it, so no widget is killed while it is being updated.
"""

from __future__ import annotations

import importlib
import os
import random
import time
import warnings
from pathlib import Path
from typing import Callable

os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

import pygame  # noqa: E402
import pygame_gui  # noqa: E402
from pygame_gui.elements import (
    UITextEntryLine,  # noqa: E402
    UIWindow,  # noqa: E402
)
from pygame_gui.windows import UIFileDialog  # noqa: E402

from app.autosave import Autosaver  # noqa: E402
from app.dialogs import ChoiceDialog, app_wording, fit_file_dialog  # noqa: E402
from app.modals import ModalHost  # noqa: E402
from app.overlays import draw_help, draw_message_line  # noqa: E402
from app.render import MazeRenderer  # noqa: E402
from app.widgets import BG, SIZE_BODY, TextCache, build_theme, project_root, theme_fonts  # noqa: E402
from sim.fileio import atomic_write_with  # noqa: E402

FPS = 60
#: Longest frame the simulation accepts; a stall (dragging the window, a breakpoint) is not replayed.
MAX_DT = 0.1
UI_SCALES = (1.0, 1.5, 2.0)
#: The smallest window each UI scale lays out in (the window is held at least this big): a
#: projector at 2x needs 1280 x 720, a laptop at 1x 800 x 560.
MIN_WINDOW = {1.0: (800, 560), 1.5: (1024, 640), 2.0: (1280, 720)}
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
GLOBAL_KEYS = (
    ("F1", "Shows or hides this help."),
    ("Esc", "Goes back to the previous screen; an open window or dialog is closed first."),
    ("F2", "Makes text and buttons bigger (1x, 1.5x, 2x) so a projected screen can be read at the back."),
    ("F11", "Switches full screen on or off."),
    ("F12", "Saves a picture of the window in saves/screenshots/."),
)


class Game(ModalHost):
    """The application: window, UI manager, scene stack, loop."""

    def __init__(
        self,
        size: tuple[int, int] = (1280, 800),
        ui_scale: float = 1.0,
        seed: int | None = None,
        screenshot_dir: str | os.PathLike | None = None,
        autosave_dir: str | os.PathLike | None = None,
    ):
        """``autosave_dir`` turns autosave on (the app passes ``saves/autosave``; tests a temporary folder)."""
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
        #: The page of the F1 help on screen (``app.help_overlay``).
        self.help_page = 0
        self._toast: tuple[str, float, bool] = ("", 0.0, False)
        self.frame = 0
        self.clock = pygame.time.Clock()
        self.screenshot_dir = (
            Path(screenshot_dir) if screenshot_dir else project_root() / "saves" / "screenshots"
        )
        self.dialog: UIFileDialog | None = None
        self._dialog_callback: Callable[[Path], None] | None = None
        self.last_screenshot: Path | None = None
        #: Where file dialogs start and Ctrl+S writes runs (tests point these at a temporary folder).
        self.mazes_dir = project_root() / "saves" / "mazes"
        self.runs_dir = project_root() / "saves" / "runs"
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

    # ------------------------------------------------------------------ helpers
    def _preload_fonts(self) -> None:
        fonts = [
            f for f in theme_fonts(self.ui_scale) if (f["point_size"], f["style"]) not in self._preloaded
        ]
        self._preloaded.update((f["point_size"], f["style"]) for f in fonts)
        if fonts:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # "already loaded" reminders are harmless
                self.manager.preload_fonts(fonts)

    def _at_least_minimum(self, size) -> tuple[int, int]:
        mw, mh = MIN_WINDOW[self.ui_scale]
        return (max(mw, int(size[0])), max(mh, int(size[1])))

    def _hold_minimum_size(self) -> None:
        """Tell the window manager the smallest size this UI scale lays out in."""
        try:
            with warnings.catch_warnings():
                warnings.simplefilter(
                    "ignore", DeprecationWarning
                )  # the display module's window is the one we want
                pygame.Window.from_display_module().minimum_size = MIN_WINDOW[self.ui_scale]
        except (pygame.error, AttributeError):  # the dummy driver, an old pygame: resized() still clamps
            pass

    @property
    def status_height(self) -> int:
        """Height of the message line at the bottom of the window; scenes lay out above it."""
        return self.text.font(self.px(SIZE_BODY)).get_linesize() + self.px(10)

    @property
    def content_bottom(self) -> int:
        """The y a scene's layout ends at (the message line is below it)."""
        return self.size[1] - self.status_height

    def px(self, value: float) -> int:
        """``value`` pixels at 1x, scaled by the UI scale."""
        return int(round(value * self.ui_scale))

    @property
    def size(self) -> tuple[int, int]:
        """The window size in pixels."""
        return self.screen.get_size()

    @property
    def scene(self):
        """The scene on top of the stack (or ``None``)."""
        return self.scenes[-1] if self.scenes else None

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

    # ------------------------------------------------------------------ scenes
    def push(self, scene) -> None:
        """Open ``scene`` on top (applied after the current frame's event/UI processing)."""
        self._pending.append(lambda: self._push(scene))

    def pop(self) -> None:
        """Go back to the scene below (never pops the last one)."""
        self._pending.append(self._pop)

    def replace(self, scene) -> None:
        """Swap the top scene for ``scene``."""
        self._pending.append(lambda: self._replace(scene))

    def make_scene(self, name: str, **kwargs):
        """A new scene of kind ``name`` (``SCENES``) built with ``kwargs``; its errors propagate.
        A scene that takes seconds to build (``BUSY_TEXT``) says so on screen first."""
        if name in BUSY_TEXT and self.screen is not None:
            from app.overlays import draw_busy

            draw_busy(self, BUSY_TEXT[name])
        module, cls = SCENES[name]
        return getattr(importlib.import_module(module), cls)(self, **kwargs)

    def open_scene(self, name: str, *, replace: bool = False, **kwargs):
        """Build scene ``name`` and push it (or swap it for the top one); returns it."""
        scene = self.make_scene(name, **kwargs)
        (self.replace if replace else self.push)(scene)
        return scene

    def try_open_scene(self, name: str, problem_title: str, **kwargs):
        """``open_scene``, but a run or maze that cannot be opened is shown in a message (returns None)."""
        from agents.errors import AgentError
        from sim.maze import MazeError

        try:
            return self.open_scene(name, **kwargs)
        except (AgentError, MazeError) as exc:
            self.show_message(app_wording(str(exc)), title=problem_title)
            return None

    def find_scene(self, name: str):
        """The topmost open scene called ``name``, or ``None``."""
        for scene in reversed(self.scenes):
            if scene.name == name:
                return scene
        return None

    def open_window(self, window: UIWindow) -> UIWindow:
        """Track a scene's extra window (closed with Esc, on a resize and on a scene change)."""
        self.close_windows()
        self.windows.append(window)
        return window

    def _press_form(self, window, button) -> None:
        if window not in self.windows:
            return
        values = window.values()
        self.windows.remove(window)
        window.kill()
        if window.actions[button](values) is False:  # a bad value: the form opens again as it was
            self.open_window(window.reopen(values))

    def close_windows(self) -> None:
        """Close the scene's extra windows (settings, forms)."""
        for window in self.windows:
            window.kill()
        self.windows.clear()

    def _push(self, scene) -> None:
        self.close_dialog()
        if self.scene is not None:
            self.scene.exit()
        self.scenes.append(scene)
        scene.enter()

    def _pop(self) -> None:
        if len(self.scenes) <= 1:
            return
        self.close_dialog()
        top = self.scenes.pop()
        self.autosave_scenes([top])
        top.exit()
        top.close()
        self.scene.enter()

    def _replace(self, scene) -> None:
        self.close_dialog()
        if self.scenes:
            top = self.scenes.pop()
            self.autosave_scenes([top])
            top.exit()
            top.close()
        self.scenes.append(scene)
        scene.enter()

    def apply_pending(self) -> None:
        """Apply queued scene changes in order."""
        while self._pending:
            self._pending.pop(0)()

    def quit(self) -> None:
        """Stop the loop after this frame."""
        self.running = False

    # ------------------------------------------------------------------ dialogs
    def open_file_dialog(
        self,
        title: str,
        callback: Callable[[Path], None],
        *,
        initial: str | os.PathLike | None = None,
        directories: bool = False,
        existing_only: bool = True,
        suffixes: set[str] | None = None,
    ) -> UIFileDialog:
        """pygame-gui's file dialog; ``callback(path)`` when the user picks a path."""
        self.close_dialog()
        w, h = self.size[0], self.content_bottom
        rect = pygame.Rect(
            0,
            0,
            min(w - self.px(20), max(int(w * 0.6), self.px(760))),
            min(h - self.px(20), max(int(h * 0.7), self.px(520))),
        )
        rect.center = (w // 2, h // 2)
        if directories:
            suffixes = {"/"}  # no file name ends in "/": a folder picker lists folders only
        # pygame-gui adds its title bar to the height asked for: ask for the rest
        title_bar = self.manager.get_theme().get_misc_data("title_bar_height", ["window"]) or "28"
        rect = pygame.Rect(rect.x, rect.y + int(title_bar) // 2, rect.width, rect.height - int(title_bar))
        self.dialog = UIFileDialog(
            rect,
            self.manager,
            window_title=title,
            initial_file_path=str(initial) if initial else None,
            allow_existing_files_only=existing_only,
            allow_picking_directories=directories,
            allowed_suffixes=suffixes,
            always_on_top=True,
        )
        # The dialog's delete button would let a stray click remove a file; this app never deletes.
        delete = self.dialog.delete_button
        delete.disable()
        delete.enable = lambda: None
        delete.hide()
        fit_file_dialog(self.dialog, self)
        self._dialog_callback = callback
        return self.dialog

    def close_dialog(self) -> None:
        """Close the open file dialog and the scene's extra windows, if any."""
        self.close_windows()
        if self.dialog is not None:
            self.dialog.kill()
        self.dialog = None
        self._dialog_callback = None

    # ------------------------------------------------------------------ autosave
    def autosave_scenes(self, scenes=None) -> list[Path]:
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

    # ------------------------------------------------------------------ window
    def set_ui_scale(self, scale: float) -> None:
        """Switch text and widget size (1, 1.5 or 2) and rebuild the scene's widgets."""
        if scale not in UI_SCALES or scale == self.ui_scale:
            return
        self.ui_scale = float(scale)
        self.close_dialog()
        self.manager.get_theme().load_theme(build_theme(self.ui_scale))
        self._preload_fonts()
        self.manager.rebuild_all_from_changed_theme_data()
        size = self._at_least_minimum(self.size)
        if size != self.size and not self.fullscreen:
            self.screen = pygame.display.set_mode(size, pygame.RESIZABLE)
            self.manager.set_window_resolution(size)
        self._hold_minimum_size()
        if self.scene is not None:
            self.scene.rebuild()
        self._rebuild_modal()
        self.notify(f"UI scale {self.ui_scale:g}x")

    def cycle_ui_scale(self) -> None:
        """1x -> 1.5x -> 2x -> 1x."""
        self.set_ui_scale(UI_SCALES[(UI_SCALES.index(self.ui_scale) + 1) % len(UI_SCALES)])

    def toggle_fullscreen(self) -> None:
        """Full screen on / off (F11)."""
        try:
            if not self.fullscreen:
                self.windowed_size = self.size
                self.screen = pygame.display.set_mode((0, 0), pygame.FULLSCREEN)
                self.fullscreen = True
            else:
                self.screen = pygame.display.set_mode(self.windowed_size, pygame.RESIZABLE)
                self.fullscreen = False
        except pygame.error as exc:
            self.notify(f"full screen is not available: {exc}", error=True)
            return
        self.resized(self.size)

    def resized(self, size: tuple[int, int]) -> None:
        """The window changed size: tell the UI manager and lay the scene out again."""
        size = self._at_least_minimum(size)
        if self.screen.get_size() != size and not self.fullscreen:
            self.screen = pygame.display.set_mode(size, pygame.RESIZABLE)
        self.manager.set_window_resolution(self.size)
        self.close_dialog()
        if self.scene is not None:
            self.scene.rebuild()
        self._rebuild_modal()

    def screenshot(self) -> Path:
        """Save the window to ``saves/screenshots/<scene>-<time>.png``."""
        self.screenshot_dir.mkdir(parents=True, exist_ok=True)
        name = self.scene.name if self.scene else "app"
        stamp = time.strftime("%Y%m%d-%H%M%S")
        path = self.screenshot_dir / f"{name}-{stamp}.png"
        n = 1
        while path.exists():
            n += 1
            path = self.screenshot_dir / f"{name}-{stamp}-{n}.png"
        atomic_write_with(path, lambda tmp: pygame.image.save(self.screen, tmp), suffix=".tmp.png")
        self.last_screenshot = path
        self.notify(f"screenshot saved: {path}")
        return path

    # ------------------------------------------------------------------ the loop
    def handle_event(self, event: pygame.event.Event) -> None:
        """Global keys, then the UI manager, then the scene."""
        if event.type == pygame.QUIT:
            self.request_quit()
            return
        if event.type == pygame.VIDEORESIZE:
            if not self.fullscreen:
                self.resized(event.size)
            return
        if event.type == pygame.KEYDOWN and self._global_key(event):
            return
        if self.help_visible and event.type in (pygame.KEYDOWN, pygame.MOUSEBUTTONDOWN):
            from app.help_overlay import turn_page

            if event.type != pygame.KEYDOWN or not turn_page(self, event.key):
                self.help_visible = False
            return
        try:
            consumed = self.manager.process_events(event)
        except IndexError as exc:
            # pygame-gui 0.6.14's text entry raises "No selected rows." when it deletes a selection
            # that its text layout has lost (random key presses in the monkey test find it): that
            # key is dropped and the app goes on. Any other IndexError is a real fault.
            if str(exc) != "No selected rows.":
                raise
            consumed = True
        if event.type == pygame_gui.UI_FILE_DIALOG_PATH_PICKED and event.ui_element is self.dialog:
            callback = self._dialog_callback
            self.dialog, self._dialog_callback = None, None
            if callback is not None:
                callback(Path(event.text))
            return
        if event.type == pygame_gui.UI_WINDOW_CLOSE and event.ui_element is self.dialog:
            self.dialog, self._dialog_callback = None, None
            return
        if (
            self.modal is not None
            and event.type == pygame_gui.UI_BUTTON_PRESSED
            and event.ui_element in self.modal.choices
        ):
            # kill() posts UI_WINDOW_CLOSE for this window; by then self.modal is the next one, so it is ignored.
            action = self.modal.choices[event.ui_element]
            self.modal.kill()
            self._modal_done(action)
            return
        if (
            self.modal is not None
            and event.type == pygame_gui.UI_WINDOW_CLOSE
            and event.ui_element is self.modal
        ):
            self._modal_done(self.modal.cancel_action)  # Esc or the close box: the last choice
            return
        if event.type == pygame_gui.UI_BUTTON_PRESSED:
            for window in list(self.windows):
                if event.ui_element in getattr(window, "actions", ()):
                    # The action runs after this frame's UI update: a question it asks is then made
                    # after the form is gone, or pygame-gui's window stack leaves it unclickable.
                    self._pending.append(lambda w=window, b=event.ui_element: self._press_form(w, b))
                    return
        if event.type == pygame_gui.UI_WINDOW_CLOSE and event.ui_element in self.windows:
            self.windows.remove(event.ui_element)
            return
        if self.modal is not None and event.type in (
            pygame.MOUSEBUTTONDOWN,
            pygame.MOUSEBUTTONUP,
            pygame.MOUSEMOTION,
            pygame.KEYDOWN,
            pygame.KEYUP,
            pygame.MOUSEWHEEL,
        ):
            return  # message and confirmation windows are modal
        if self.dialog is not None and event.type in (
            pygame.MOUSEBUTTONDOWN,
            pygame.MOUSEBUTTONUP,
            pygame.MOUSEMOTION,
            pygame.KEYDOWN,
            pygame.KEYUP,
            pygame.MOUSEWHEEL,
        ):
            return  # the file dialog is modal
        if self.windows and event.type in (
            pygame.MOUSEBUTTONDOWN,
            pygame.MOUSEBUTTONUP,
            pygame.KEYDOWN,
            pygame.KEYUP,
            pygame.MOUSEWHEEL,
        ):
            return  # so are the settings and generate forms
        if event.type == pygame.KEYDOWN and self.typing():
            return
        if self.scene is not None:
            self.scene.handle_event(event, consumed)

    def _global_key(self, event) -> bool:
        key = event.key
        if key == pygame.K_F1:
            self.help_visible, self.help_page = not self.help_visible, 0
        elif key == pygame.K_F2:
            self.cycle_ui_scale()
        elif key == pygame.K_F11:
            self.toggle_fullscreen()
        elif key == pygame.K_F12:
            self._pending.append(self._screenshot_after_draw)
        elif key == pygame.K_ESCAPE:
            if self.dialog is not None:
                self.close_dialog()
            elif self.modal is not None:
                self.modal.kill()  # posts UI_WINDOW_CLOSE: the "no" answer
            elif self.windows:
                self.windows.pop().kill()
            elif self.help_visible:
                self.help_visible = False
            elif self.typing():
                self.manager.set_focus_set(None)
            elif self.scene is not None:
                self.scene.back()
        else:
            return False
        return True

    def _screenshot_after_draw(self) -> None:
        self._shot_requested = True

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
            draw_message_line(self, *self._toast[::2])
        if self.help_visible:
            draw_help(self)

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
