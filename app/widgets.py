"""Shared pieces of the GUI: palette, fonts and a text cache, the pygame-gui theme, layout helpers.

Text the scenes draw themselves (HUD, panels, help) goes through :class:`TextCache`, so a
frame re-renders only the strings that changed. Sizes are given at 1x and multiplied by the
UI scale (1x, 1.5x, 2x) so a projector shows readable text.
"""

from __future__ import annotations

from collections import OrderedDict
from importlib import resources
from pathlib import Path

import pygame
from pygame_gui.elements import UIDropDownMenu

#: The colour palette (projector-friendly: saturated colours on a dark background).
BG = (18, 20, 26)
PANEL_BG = (30, 34, 44)
PANEL_BORDER = (70, 78, 96)
TEXT = (236, 238, 244)
TEXT_DIM = (160, 168, 186)
ACCENT = (255, 200, 60)
GOOD = (90, 220, 120)
BAD = (255, 95, 95)

#: Base font sizes at 1x.
SIZE_SMALL = 15
SIZE_BODY = 18
SIZE_HEAD = 22
SIZE_TITLE = 44


def _font_path(bold: bool) -> str:
    name = "NotoSans-Bold.ttf" if bold else "NotoSans-Regular.ttf"
    return str(resources.files("pygame_gui.data") / name)


class TextCache:
    """Rendered text surfaces keyed by (text, size, colour, bold); least recently used dropped."""

    def __init__(self, capacity: int = 800):
        self.capacity = capacity
        self._fonts: dict[tuple[int, bool], pygame.font.Font] = {}
        self._surfaces: OrderedDict[tuple, pygame.Surface] = OrderedDict()
        #: When a list, every ``draw`` appends (text, rect) to it: the layout test reads what a frame drew.
        self.record: list[tuple[str, pygame.Rect]] | None = None

    def font(self, size: int, bold: bool = False) -> pygame.font.Font:
        """The Noto Sans font (the one pygame-gui uses) at ``size`` pixels."""
        key = (int(size), bool(bold))
        font = self._fonts.get(key)
        if font is None:
            font = self._fonts[key] = pygame.font.Font(_font_path(bold), max(6, int(size)))
        return font

    def render(self, text: str, size: int, colour=TEXT, bold: bool = False) -> pygame.Surface:
        """The surface of ``text`` (anti-aliased, transparent background)."""
        key = (text, int(size), tuple(colour), bold)
        surf = self._surfaces.get(key)
        if surf is None:
            surf = self.font(size, bold).render(text, True, colour)
            self._surfaces[key] = surf
            if len(self._surfaces) > self.capacity:
                self._surfaces.popitem(last=False)
        else:
            self._surfaces.move_to_end(key)
        return surf

    def draw(
        self,
        surface: pygame.Surface,
        text: str,
        pos,
        size: int,
        colour=TEXT,
        bold: bool = False,
        anchor: str = "topleft",
    ) -> pygame.Rect:
        """Blit ``text`` with its ``anchor`` (a pygame.Rect attribute name) at ``pos``; returns its rect."""
        surf = self.render(text, size, colour, bold)
        rect = surf.get_rect(**{anchor: (int(pos[0]), int(pos[1]))})
        surface.blit(surf, rect)
        if self.record is not None:
            self.record.append((text, rect))
        return rect


def build_theme(scale: float) -> dict:
    """The pygame-gui theme: dark, high-contrast, fonts at ``scale`` (1, 1.5 or 2)."""
    size = str(int(round(16 * scale)))
    base = {
        "colours": {
            "normal_bg": "#323a4c",
            "hovered_bg": "#46516a",
            "disabled_bg": "#23262e",
            "selected_bg": "#2f6fdf",
            "active_bg": "#2f6fdf",
            "dark_bg": "#1b1f29",
            "normal_text": "#f0f2f6",
            "hovered_text": "#ffffff",
            "disabled_text": "#7c8292",
            "selected_text": "#ffffff",
            "active_text": "#ffffff",
            "normal_border": "#5a647c",
            "hovered_border": "#9aa6c2",
            "disabled_border": "#333844",
            "selected_border": "#8fb4ff",
            "active_border": "#8fb4ff",
            "text_cursor": "#ffffff",
            "filled_bar": "#2f6fdf",
            "unfilled_bar": "#46516a",
        },
        "font": {"name": "noto_sans", "size": size},
        "misc": {
            "border_width": "1",
            "shadow_width": "0",
            "shape": "rounded_rectangle",
            "shape_corner_radius": "4",
        },
    }
    item_height = {"list_item_height": str(int(round(26 * scale)))}  # rows tall enough for the scaled font
    return {
        "defaults": base,
        "button": {"font": {"name": "noto_sans", "size": size}},
        "label": {"font": {"name": "noto_sans", "size": size}, "colours": {"dark_bg": "#00000000"}},
        "text_entry_line": {"font": {"name": "noto_sans", "size": size}},
        "text_box": {"font": {"name": "noto_sans", "size": size}},
        "tool_tip": {"font": {"name": "noto_sans", "size": size}},
        "selection_list": {"font": {"name": "noto_sans", "size": size}, "misc": item_height},
        "drop_down_menu": {"font": {"name": "noto_sans", "size": size}, "misc": item_height},
        "window": {
            "font": {"name": "noto_sans", "size": size},
            "misc": {"title_bar_height": str(int(round(30 * scale)))},
        },
        "#toggle_on": {
            "colours": {"normal_bg": "#2f6fdf", "hovered_bg": "#4a86f0", "normal_border": "#8fb4ff"}
        },
        "#primary": {
            "colours": {"normal_bg": "#1f8a4c", "hovered_bg": "#27a85d", "normal_border": "#5ee08f"}
        },
    }


def theme_fonts(scale: float) -> list[dict]:
    """The fonts :func:`build_theme` uses, for ``UIManager.preload_fonts``."""
    size = int(round(16 * scale))
    return [
        {"name": "noto_sans", "point_size": size, "style": "regular", "antialiased": 1},
        {"name": "noto_sans", "point_size": size, "style": "bold", "antialiased": 1},
    ]


class FlowLayout:
    """Places widgets left to right in rows that wrap at ``rect.right``."""

    def __init__(self, rect: pygame.Rect, height: int, gap: int):
        self.rect = pygame.Rect(rect)
        self.height = height
        self.gap = gap
        self.x = self.rect.x
        self.y = self.rect.y

    def next(self, width: int) -> pygame.Rect:
        """The rect of the next widget of ``width`` pixels."""
        width = min(width, self.rect.width)
        if self.x > self.rect.x and self.x + width > self.rect.right:
            self.newline()
        out = pygame.Rect(self.x, self.y, width, self.height)
        self.x += width + self.gap
        return out

    def group(self, widths: list[int], gap: int | None = None) -> list[pygame.Rect]:
        """Rects for widgets that stay on one row (a label and its slider): wraps before them if needed."""
        gap = self.gap if gap is None else gap
        total = sum(widths) + gap * (len(widths) - 1)
        if self.x > self.rect.x and self.x + total > self.rect.right:
            self.newline()
        rects = []
        for width in widths:
            rects.append(pygame.Rect(self.x, self.y, min(width, self.rect.right - self.x), self.height))
            self.x += width + gap
        self.x += self.gap - gap
        return rects

    def newline(self) -> None:
        """Start a new row."""
        self.x = self.rect.x
        self.y += self.height + self.gap

    @property
    def bottom(self) -> int:
        """The y just below the last row."""
        return self.y + self.height


def text_width(cache: TextCache, text: str, size: int, pad: int) -> int:
    """Width of a button that shows ``text`` at ``size`` with ``pad`` pixels each side."""
    return cache.font(size).size(text)[0] + 2 * pad


def draw_panel(surface: pygame.Surface, rect: pygame.Rect, radius: int = 6) -> None:
    """A filled rounded panel with a thin border."""
    pygame.draw.rect(surface, PANEL_BG, rect, border_radius=radius)
    pygame.draw.rect(surface, PANEL_BORDER, rect, width=1, border_radius=radius)


def project_root() -> Path:
    """The repository root (the folder holding main.py)."""
    return Path(__file__).resolve().parent.parent


def wrap_text(cache: TextCache, text: str, size: int, width: int, bold: bool = False) -> list[str]:
    """Split ``text`` into lines no wider than ``width`` pixels (breaking at spaces)."""
    font = cache.font(size, bold)
    lines: list[str] = []
    for paragraph in text.split("\n"):
        line = ""
        for word in paragraph.split(" "):
            trial = f"{line} {word}" if line else word
            if font.size(trial)[0] <= width or not line:
                line = trial
            else:
                lines.append(line)
                line = word
        lines.append(line)
    return lines


class WideDropDown(UIDropDownMenu):
    """A drop-down whose open list is as wide as its button (pygame-gui leaves out the arrow's width)."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        expanded = self.menu_states["expanded"]
        original_start = expanded.start

        def start(should_rebuild: bool = True) -> None:
            original_start(should_rebuild)
            options = expanded.options_selection_list
            if options is not None:
                options.set_dimensions((self.relative_rect.width, options.relative_rect.height))

        expanded.start = start


def fit_text(cache: TextCache, text: str, size: int, width: int, bold: bool = False) -> str:
    """``text``, shortened with an ellipsis to at most ``width`` pixels (names in a narrow panel)."""
    font = cache.font(size, bold)
    if font.size(text)[0] <= width:
        return text
    while len(text) > 1 and font.size(text + "…")[0] > width:
        text = text[:-1]
    return text + "…"
