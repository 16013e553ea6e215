"""The app's one event loop, one pygame-gui ``UIManager`` and a stack of scenes.

``Game.tick(dt)`` is one frame: events (global keys first, then the UI, then the scene),
the scene's fixed-step update, the UI update, drawing. ``run()`` paces frames with a real
clock; ``run_frames(n)`` runs n frames with a fixed ``dt`` and no clock (tests, the GUI
benchmark). Scene changes asked for inside a frame (a button's ``command=`` runs inside
``UIManager.update``) are applied after it, so no widget is killed while it is being updated.
"""
from __future__ import annotations

import html
import os
import random
import time
import warnings
from pathlib import Path
from typing import Callable

os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

import pygame  # noqa: E402
import pygame_gui  # noqa: E402
from pygame_gui.elements import UITextEntryLine  # noqa: E402
from pygame_gui.elements import UIWindow  # noqa: E402
from pygame_gui.windows import UIConfirmationDialog, UIFileDialog, UIMessageWindow  # noqa: E402

from app.autosave import Autosaver  # noqa: E402
from sim.fileio import atomic_write_with  # noqa: E402
from app.render import MazeRenderer  # noqa: E402
from app.widgets import (  # noqa: E402
    ACCENT, BAD, BG, PANEL_BORDER, SIZE_BODY, SIZE_HEAD, TEXT, TEXT_DIM, TextCache, build_theme, project_root, theme_fonts,
)

FPS = 60
#: Longest frame the simulation accepts; a stall (dragging the window, a breakpoint) is not replayed.
MAX_DT = 0.1
UI_SCALES = (1.0, 1.5, 2.0)
GLOBAL_KEYS = (
    ("F1", "show / hide this help"),
    ("Esc", "back to the previous screen (closes a dialog first)"),
    ("F2", "UI scale 1x / 1.5x / 2x (projectors)"),
    ("F11", "full screen on / off"),
    ("F12", "screenshot to saves/screenshots/"),
)


class Game:
    """The application: window, UI manager, scene stack, loop."""

    def __init__(self, size: tuple[int, int] = (1280, 800), ui_scale: float = 1.0, seed: int | None = None,
                 screenshot_dir: str | os.PathLike | None = None, autosave_dir: str | os.PathLike | None = None):
        """``autosave_dir`` turns autosave on (the app passes ``saves/autosave``; tests a temporary folder)."""
        pygame.display.init()
        pygame.font.init()
        self.windowed_size = tuple(size)
        self.fullscreen = False
        self.screen = pygame.display.set_mode(self.windowed_size, pygame.RESIZABLE)
        pygame.display.set_caption("DDQNA Maze Lab")
        self.ui_scale = float(ui_scale) if ui_scale in UI_SCALES else 1.0
        self.manager = pygame_gui.UIManager(self.screen.get_size(), build_theme(self.ui_scale), enable_live_theme_updates=False)
        self._preloaded: set[tuple] = set()
        self._preload_fonts()
        self.text = TextCache()
        self.renderer = MazeRenderer()
        self.rng = random.Random(seed)
        self.scenes: list = []
        self._pending: list[Callable[[], None]] = []
        self.running = True
        self.help_visible = False
        self._toast: tuple[str, float, bool] = ("", 0.0, False)
        self.frame = 0
        self.clock = pygame.time.Clock()
        self.screenshot_dir = Path(screenshot_dir) if screenshot_dir else project_root() / "saves" / "screenshots"
        self.dialog: UIFileDialog | None = None
        self._dialog_callback: Callable[[Path], None] | None = None
        self.last_screenshot: Path | None = None
        #: Where file dialogs start and Ctrl+S writes runs (tests point these at a temporary folder).
        self.mazes_dir = project_root() / "saves" / "mazes"
        self.runs_dir = project_root() / "saves" / "runs"
        #: Autosave of the editor's maze and the training in progress (``None``: off).
        self.autosave: Autosaver | None = Autosaver(autosave_dir) if autosave_dir else None
        #: The open message or confirmation window (modal), and the ones waiting behind it.
        self.modal: UIWindow | None = None
        self._modal_actions: tuple[Callable[[], None] | None, Callable[[], None] | None] = (None, None)
        self._modal_queue: list[tuple[Callable[[], UIWindow], Callable[[], None] | None, Callable[[], None] | None]] = []

    # ------------------------------------------------------------------ helpers
    def _preload_fonts(self) -> None:
        fonts = [f for f in theme_fonts(self.ui_scale) if (f["point_size"], f["style"]) not in self._preloaded]
        self._preloaded.update((f["point_size"], f["style"]) for f in fonts)
        if fonts:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # "already loaded" reminders are harmless
                self.manager.preload_fonts(fonts)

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
    def open_file_dialog(self, title: str, callback: Callable[[Path], None], *, initial: str | os.PathLike | None = None,
                         directories: bool = False, existing_only: bool = True, suffixes: set[str] | None = None) -> UIFileDialog:
        """pygame-gui's file dialog; ``callback(path)`` when the user picks a path."""
        self.close_dialog()
        w, h = self.size
        rect = pygame.Rect(0, 0, max(300, min(int(w * 0.7), self.px(760))), max(320, min(int(h * 0.8), self.px(560))))
        rect.center = (w // 2, h // 2)
        self.dialog = UIFileDialog(
            rect, self.manager, window_title=title, initial_file_path=str(initial) if initial else None,
            allow_existing_files_only=existing_only, allow_picking_directories=directories,
            allowed_suffixes=suffixes, always_on_top=True,
        )
        # The dialog's delete button would let a stray click remove a file; this app never deletes.
        delete = self.dialog.delete_button
        delete.disable()
        delete.enable = lambda: None
        delete.hide()
        self._dialog_callback = callback
        return self.dialog

    def close_dialog(self) -> None:
        """Close the open file dialog, if any."""
        if self.dialog is not None:
            self.dialog.kill()
        self.dialog = None
        self._dialog_callback = None

    def _modal_rect(self, height: int) -> pygame.Rect:
        w, h = self.size
        rect = pygame.Rect(0, 0, max(300, min(w - 40, self.px(620))), max(220, min(h - 40, self.px(height))))
        rect.center = (w // 2, h // 2)
        return rect

    def show_message(self, text: str, title: str = "Problem", error: bool = True) -> None:
        """A message window (modal; Dismiss or Esc closes it), also on the message line."""
        self.notify(text, seconds=10, error=error)

        def make() -> UIWindow:
            window = UIMessageWindow(self._modal_rect(240), html.escape(text, quote=False), self.manager, window_title=title, always_on_top=True)
            window.set_blocking(True)
            return window

        self._queue_modal(make, None, None)

    def confirm(self, text: str, on_yes: Callable[[], None], on_no: Callable[[], None] | None = None, *,
                title: str = "Confirm", action: str = "OK") -> None:
        """A yes / no window (modal): ``on_yes()`` for the action button, ``on_no()`` for Cancel, the close box or Esc."""
        def make() -> UIWindow:
            return UIConfirmationDialog(self._modal_rect(240), html.escape(text, quote=False), self.manager, window_title=title,
                                        action_short_name=action, blocking=True, always_on_top=True)

        self._queue_modal(make, on_yes, on_no)

    def _queue_modal(self, make, on_yes, on_no) -> None:
        self._modal_queue.append((make, on_yes, on_no))
        self._show_next_modal()

    def _show_next_modal(self) -> None:
        if self.modal is None and self._modal_queue:
            make, on_yes, on_no = self._modal_queue.pop(0)
            self.modal = make()
            self._modal_actions = (on_yes, on_no)

    def _modal_done(self, confirmed: bool) -> None:
        on_yes, on_no = self._modal_actions
        self.modal, self._modal_actions = None, (None, None)
        action = on_yes if confirmed else on_no
        if action is not None:
            action()
        self._show_next_modal()

    # ------------------------------------------------------------------ autosave
    def autosave_scenes(self, scenes=None) -> list[Path]:
        """Let every scene (or ``scenes``) with an ``autosave`` method write its autosave now."""
        if self.autosave is None:
            return []
        written = []
        for scene in list(self.scenes if scenes is None else scenes):
            save = getattr(scene, "autosave", None)
            if save is None:
                continue
            try:
                path = save(self.autosave)
            except Exception as exc:  # a full disk, a read-only folder, a torch error: say so, keep the session
                self.notify(f"autosave failed: {getattr(exc, 'strerror', None) or exc}", seconds=8, error=True)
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
        if self.scene is not None:
            self.scene.rebuild()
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
        size = (max(320, int(size[0])), max(240, int(size[1])))
        if self.screen.get_size() != size and not self.fullscreen:
            self.screen = pygame.display.set_mode(size, pygame.RESIZABLE)
        self.manager.set_window_resolution(self.size)
        self.close_dialog()
        if self.scene is not None:
            self.scene.rebuild()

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
            self.quit()
            return
        if event.type == pygame.VIDEORESIZE:
            if not self.fullscreen:
                self.resized(event.size)
            return
        if event.type == pygame.KEYDOWN and self._global_key(event):
            return
        if self.help_visible and event.type in (pygame.KEYDOWN, pygame.MOUSEBUTTONDOWN):
            self.help_visible = False
            return
        consumed = self.manager.process_events(event)
        if event.type == pygame_gui.UI_FILE_DIALOG_PATH_PICKED and event.ui_element is self.dialog:
            callback = self._dialog_callback
            self.dialog, self._dialog_callback = None, None
            if callback is not None:
                callback(Path(event.text))
            return
        if event.type == pygame_gui.UI_WINDOW_CLOSE and event.ui_element is self.dialog:
            self.dialog, self._dialog_callback = None, None
            return
        if self.modal is not None and event.type in (pygame_gui.UI_CONFIRMATION_DIALOG_CONFIRMED, pygame_gui.UI_WINDOW_CLOSE) \
                and event.ui_element is self.modal:
            # Confirm posts CONFIRMED, then its kill() posts CLOSE; by then self.modal is the next window.
            self._modal_done(event.type == pygame_gui.UI_CONFIRMATION_DIALOG_CONFIRMED)
            return
        if self.modal is not None and event.type in (pygame.MOUSEBUTTONDOWN, pygame.MOUSEBUTTONUP, pygame.MOUSEMOTION,
                                                     pygame.KEYDOWN, pygame.KEYUP, pygame.MOUSEWHEEL):
            return  # message and confirmation windows are modal
        if self.dialog is not None and event.type in (pygame.MOUSEBUTTONDOWN, pygame.MOUSEBUTTONUP, pygame.MOUSEMOTION,
                                                      pygame.KEYDOWN, pygame.KEYUP, pygame.MOUSEWHEEL):
            return  # the file dialog is modal
        if event.type == pygame.KEYDOWN and self.typing():
            return
        if self.scene is not None:
            self.scene.handle_event(event, consumed)

    def _global_key(self, event) -> bool:
        key = event.key
        if key == pygame.K_F1:
            self.help_visible = not self.help_visible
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
            self._draw_toast()
        if self.help_visible:
            self._draw_help()

    def _draw_toast(self) -> None:
        text, _, error = self._toast
        size = self.px(SIZE_BODY)
        surf = self.text.render(text, size, BAD if error else TEXT)
        w, h = self.size
        rect = surf.get_rect(midbottom=(w // 2, h - self.px(10)))
        if rect.width > w - 20:
            rect.left = 10
        back = rect.inflate(self.px(24), self.px(12))
        pygame.draw.rect(self.screen, (10, 12, 16), back, border_radius=6)
        pygame.draw.rect(self.screen, BAD if error else ACCENT, back, width=2, border_radius=6)
        self.screen.blit(surf, rect)

    def _draw_help(self) -> None:
        w, h = self.size
        shade = pygame.Surface((w, h), pygame.SRCALPHA)
        shade.fill((0, 0, 0, 200))
        self.screen.blit(shade, (0, 0))
        lines = [("", "Keys everywhere")] + list(GLOBAL_KEYS)
        if self.scene is not None:
            lines += [("", f"Keys in the {self.scene.title}")] + list(self.scene.help_lines())
        size = self.px(SIZE_BODY)
        line_h = int(size * 1.55)
        key_w = max(self.text.font(size, True).size(k)[0] for k, _ in lines) + self.px(24)
        text_w = max(self.text.font(size).size(t)[0] for _, t in lines)
        box = pygame.Rect(0, 0, min(w - 20, key_w + text_w + self.px(60)), min(h - 20, line_h * (len(lines) + 2) + self.px(20)))
        box.center = (w // 2, h // 2)
        pygame.draw.rect(self.screen, (26, 30, 40), box, border_radius=10)
        pygame.draw.rect(self.screen, PANEL_BORDER, box, width=2, border_radius=10)
        x, y = box.x + self.px(30), box.y + self.px(20)
        for key, text in lines:
            if not key:
                self.text.draw(self.screen, text, (x, y), self.px(SIZE_HEAD), ACCENT, bold=True)
            else:
                self.text.draw(self.screen, key, (x, y), size, TEXT, bold=True)
                self.text.draw(self.screen, text, (x + key_w, y), size, TEXT_DIM)
            y += line_h
        self.text.draw(self.screen, "press any key to close", (box.centerx, box.bottom - self.px(12)), self.px(15), TEXT_DIM, anchor="midbottom")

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
