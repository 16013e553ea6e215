"""``Scene``: what every screen of the app implements.

A scene creates its widgets in ``build()`` (called on enter, on resize and on a UI-scale
change) and kills them on exit; its state (maze, trainer, replay) lives on across rebuilds.
It never polls events itself: ``Game`` hands it each event after the UI manager has seen it.
"""

from __future__ import annotations

import pygame
from pygame_gui.core import ObjectID

from app.ui.forms import SceneButton
from app.ui.layout import FlowLayout
from app.ui.text import text_width


class Scene:
    """Base class of the menu, editor, train and replay scenes."""

    name = "scene"
    """Short name used in screenshot file names."""
    title = "scene"
    """What the help overlay calls the scene."""
    projector_panel_min = 320
    """The side panel's least width (1x px) in the projector layout (``projector``): at 2x in a
    1280 px window the toolbar then takes two rows, and the maze keeps over 90 % of the height."""

    def __init__(self, game):
        self.game = game
        self._widgets: list = []
        self.active = False

    # ------------------------------------------------------------------ life cycle
    def enter(self) -> None:
        """The scene became the top one: build its widgets."""
        self.active = True
        self.build()

    def exit(self) -> None:
        """The scene is covered or removed: kill its widgets."""
        self.active = False
        self.kill_widgets()

    def close(self) -> None:
        """The scene is removed for good: release what it holds."""

    def rebuild(self) -> None:
        """Lay the widgets out again (window resized, UI scale changed)."""
        if self.active:
            self.kill_widgets()
            self.build()

    def build(self) -> None:
        """Create the scene's widgets for the current window size and UI scale."""

    def kill_widgets(self) -> None:
        """Kill every widget this scene created."""
        for widget in self._widgets:
            widget.kill()
        self._widgets.clear()

    def add(self, widget):
        """Track ``widget`` so it is killed with the scene's widgets."""
        self._widgets.append(widget)
        return widget

    def button(
        self, rect, text: str, command, tooltip: str | None = None, primary: bool = False
    ) -> SceneButton:
        """A pygame-gui button with a ``command=`` callback."""
        object_id = ObjectID(class_id="@scene_button", object_id="#primary" if primary else None)
        # pygame-gui passes the click data to a one-parameter callable; ours take none.
        return self.add(
            SceneButton(
                pygame.Rect(rect),
                text,
                self.game.manager,
                command=lambda: command(),
                tool_tip_text=tooltip,
                object_id=object_id,
            )
        )

    @property
    def projector(self) -> bool:
        """The projector layout (UI scale 1.5x and 2x): the maze takes the whole height on the left
        and the toolbar moves to the top of the side panel, so big buttons do not shrink the maze."""
        return self.game.ui_scale >= 1.5

    def _projector_split(self, bottom_reserve: int = 0) -> tuple[int, int]:
        """(x, width) of the side panel in the projector layout: the maze gets a square as tall as the window."""
        g = self.game
        w, pad = g.size[0], g.px(8)
        height = g.content_bottom - 2 * pad - bottom_reserve
        side = max(g.px(60), min(height, w - 3 * pad - g.px(self.projector_panel_min)))
        x = 2 * pad + side
        return x, w - pad - x

    def toolbar(self, back: bool = True) -> tuple[FlowLayout, int, int]:
        """The flow layout of the scene's top toolbar, with its padding and button height in px
        (one place for the toolbar metrics, scaled with the UI); starts with a Back button. In the
        projector layout the toolbar heads the side panel's column instead of the window."""
        g = self.game
        pad, button_h = g.px(8), self.button_height
        if self.projector:
            x, width = self._projector_split()
            flow = FlowLayout(pygame.Rect(x, pad, width, g.size[1]), button_h, g.px(6))
        else:
            flow = FlowLayout(pygame.Rect(pad, pad, g.size[0] - 2 * pad, g.size[1]), button_h, g.px(6))
        if back:
            self.back_button = self.button(
                flow.next(self.button_width("Back")), "Back", self.back, tooltip="Esc"
            )
        return flow, pad, button_h

    @property
    def button_height(self) -> int:
        """A button tall enough for the theme font at the current UI scale (less margin on a
        projector, where every row of the side column counts)."""
        g = self.game
        return g.text.font(g.px(16)).get_linesize() + g.px(6 if self.projector else 10)

    def split_main(
        self, top: int, panel_pref: int, panel_min: int = 260, bottom_reserve: int = 0
    ) -> tuple[pygame.Rect, pygame.Rect]:
        """(maze rect, panel rect) below ``top``: the maze gets a square as tall as the space
        left, the side panel what remains (between ``panel_min`` and ``panel_pref`` at 1x)."""
        g = self.game
        w = g.size[0]
        pad = g.px(8)
        bottom = g.content_bottom - pad
        if self.projector:
            x, width = self._projector_split()
            panel = pygame.Rect(x, top, width, bottom - top)
            maze = pygame.Rect(pad, pad, x - 2 * pad, bottom - pad - bottom_reserve)
            return maze, panel
        height = bottom - top
        panel_w = max(
            min(g.px(panel_pref), w - 3 * pad - (height - bottom_reserve)),
            min(g.px(panel_min), int(w * 0.45)),
        )
        panel = pygame.Rect(w - panel_w - pad, top, panel_w, height)
        maze = pygame.Rect(pad, top, panel.x - 2 * pad, height - bottom_reserve)
        return maze, panel

    def button_width(self, text: str) -> int:
        """A button width that fits ``text`` at the current UI scale (narrower margins on a
        projector, where the side column holds the toolbar)."""
        return text_width(self.game.text, text, self.game.px(16), self.game.px(8 if self.projector else 11))

    # ------------------------------------------------------------------ per frame
    def back(self) -> None:
        """Esc: go back to the previous scene."""
        self.game.pop()

    def handle_event(self, event: pygame.event.Event, consumed: bool) -> None:
        """One event the UI manager has seen (``consumed`` when a widget used it)."""

    def update(self, dt: float) -> None:
        """Advance the scene by ``dt`` seconds."""

    def draw(self, surface: pygame.Surface) -> None:
        """Draw everything that is not a widget."""

    def help_lines(self) -> list[tuple[str, str]]:
        """(key, what it does) for the help overlay."""
        return []
