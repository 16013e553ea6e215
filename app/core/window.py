"""``WindowHost``: the window half of ``Game``: its size, the UI scale, full screen, screenshots
(what it needs of the game is ``WindowHostNeeds``).

The window is never smaller than the UI scale lays out in (``MIN_WINDOW``); a change of size
or scale closes the open dialog and extra windows and has the scene and the open question
lay themselves out again.
"""

from __future__ import annotations

import time
import warnings
from pathlib import Path
from typing import Any, Protocol

import pygame
import pygame_gui

from app.core.overlays import Canvas
from app.ui.text import TextCache
from app.ui.theme import build_theme, theme_fonts
from infra.fileio import atomic_write_with

UI_SCALES = (1.0, 1.5, 2.0)
#: The smallest window each UI scale lays out in (the window is held at least this big): a
#: projector at 2x needs 1280 x 720, a laptop at 1x 800 x 560.
MIN_WINDOW = {1.0: (800, 560), 1.5: (1024, 640), 2.0: (1280, 720)}
#: Screen height a window leaves free for its title bar and the desktop's panels (as the first
#: window, ``app.commands.gui.SCREEN_MARGIN_Y``).
SCREEN_MARGIN_Y = 64


def desktop_size() -> tuple[int, int] | None:
    """The size of the first screen, or None when SDL cannot say."""
    try:
        sizes = pygame.display.get_desktop_sizes()
    except (pygame.error, AttributeError):
        return None
    return tuple(sizes[0]) if sizes else None


class WindowHostNeeds(Protocol):
    """What ``WindowHost`` needs of the class it is mixed into (``Game``; the app's host test checks
    that a game has all of it and that the mixin uses nothing else)."""

    screen: pygame.Surface
    manager: pygame_gui.UIManager
    text: TextCache
    ui_scale: float
    fullscreen: bool
    #: the window's size when it is not full screen
    windowed_size: tuple[int, int]
    #: the (point size, style) pairs of the fonts pygame-gui has loaded
    _preloaded: set[tuple]
    screenshot_dir: Path
    last_screenshot: Path | None

    @property
    def scene(self) -> Any: ...

    def notify(self, text: str, seconds: float = 5.0, error: bool = False) -> None: ...

    def remember(self, **changes) -> None: ...

    def close_dialog(self) -> None: ...

    def _rebuild_modal(self) -> None: ...


class WindowHost:
    """The window of ``Game``."""

    def _preload_fonts(self: WindowHostNeeds) -> None:
        fonts = [
            f for f in theme_fonts(self.ui_scale) if (f["point_size"], f["style"]) not in self._preloaded
        ]
        self._preloaded.update((f["point_size"], f["style"]) for f in fonts)
        if fonts:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # "already loaded" reminders are harmless
                self.manager.preload_fonts(fonts)

    def _at_least_minimum(self: WindowHostNeeds, size) -> tuple[int, int]:
        mw, mh = MIN_WINDOW[self.ui_scale]
        return (max(mw, int(size[0])), max(mh, int(size[1])))

    def _hold_minimum_size(self: WindowHostNeeds) -> None:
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
    def canvas(self: WindowHostNeeds) -> Canvas:
        """What the overlays draw on: the window's surface, the text cache, the UI scale."""
        return Canvas(self.screen, self.text, self.ui_scale)

    @property
    def status_height(self: WindowHostNeeds) -> int:
        """Height of the message line at the bottom of the window; scenes lay out above it."""
        return self.canvas.status_height

    @property
    def content_bottom(self: WindowHostNeeds) -> int:
        """The y a scene's layout ends at (the message line is below it)."""
        return self.size[1] - self.status_height

    def px(self: WindowHostNeeds, value: float) -> int:
        """``value`` pixels at 1x, scaled by the UI scale."""
        return int(round(value * self.ui_scale))

    @property
    def size(self: WindowHostNeeds) -> tuple[int, int]:
        """The window size in pixels."""
        return self.screen.get_size()

    def set_ui_scale(self: WindowHostNeeds, scale: float) -> None:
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
        self.remember(ui_scale=self.ui_scale)  # for the next start (its failure is the message then)

    def cycle_ui_scale(self: WindowHostNeeds) -> None:
        """1x -> 1.5x -> 2x -> 1x."""
        self.set_ui_scale(UI_SCALES[(UI_SCALES.index(self.ui_scale) + 1) % len(UI_SCALES)])

    def toggle_fullscreen(self: WindowHostNeeds) -> None:
        """Full screen on / off (F11)."""
        try:
            if not self.fullscreen:
                self.windowed_size = self.size
                self.screen = pygame.display.set_mode((0, 0), pygame.FULLSCREEN)
                self.fullscreen = True
            else:
                self.screen = pygame.display.set_mode(self._windowed_fit(), pygame.RESIZABLE)
                self.fullscreen = False
                self._centre_window()
        except pygame.error as exc:
            self.notify(f"full screen is not available: {exc}", error=True)
            return
        self.resized(self.size)

    def _windowed_fit(self: WindowHostNeeds) -> tuple[int, int]:
        """The window's size back from full screen: the size it had, made to fit the screen with
        its title bar and the desktop's panels (never under the UI scale's minimum)."""
        width, height = self.windowed_size
        desktop = desktop_size()
        if desktop is not None:
            width, height = min(width, desktop[0]), min(height, desktop[1] - SCREEN_MARGIN_Y)
        return self._at_least_minimum((width, height))

    def _centre_window(self: WindowHostNeeds) -> None:
        """Back from full screen the window manager may keep the full screen's corner: centre it."""
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", DeprecationWarning)
                pygame.Window.from_display_module().position = pygame.WINDOWPOS_CENTERED
        except (pygame.error, AttributeError):  # an old pygame: the window stays where it is
            pass

    def resized(self: WindowHostNeeds, size: tuple[int, int]) -> None:
        """The window changed size: tell the UI manager and lay the scene out again."""
        size = self._at_least_minimum(size)
        if self.screen.get_size() != size and not self.fullscreen:
            self.screen = pygame.display.set_mode(size, pygame.RESIZABLE)
        self.manager.set_window_resolution(self.size)
        self.close_dialog()
        if self.scene is not None:
            self.scene.rebuild()
        self._rebuild_modal()

    def screenshot(self: WindowHostNeeds) -> Path:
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
