"""Text the scenes draw themselves: the font, a cache of rendered strings, measuring and wrapping.

Text the scenes draw themselves (HUD, panels, help) goes through :class:`TextCache`, so a
frame re-renders only the strings that changed.
"""

from __future__ import annotations

from collections import OrderedDict
from importlib import resources

import pygame

from app.ui.theme import TEXT


def _font_path(bold: bool) -> str:
    name = "NotoSans-Bold.ttf" if bold else "NotoSans-Regular.ttf"
    return str(resources.files("pygame_gui.data") / name)


class TextCache:
    """Rendered text surfaces keyed by (text, size, colour, bold); least recently used dropped."""

    def __init__(self, capacity: int = 800):
        self.capacity = capacity
        self._fonts: dict[tuple[int, bool], pygame.font.Font] = {}
        self._surfaces: OrderedDict[tuple, pygame.Surface] = OrderedDict()
        #: ``wrap_text``'s answers by (text, size, width, bold), oldest first
        self.wraps: dict[tuple, list[str]] = {}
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


def text_width(cache: TextCache, text: str, size: int, pad: int) -> int:
    """Width of a button that shows ``text`` at ``size`` with ``pad`` pixels each side."""
    return cache.font(size).size(text)[0] + 2 * pad


def wrap_text(cache: TextCache, text: str, size: int, width: int, bold: bool = False) -> list[str]:
    """Split ``text`` into lines no wider than ``width`` pixels (breaking at spaces). The panels
    lay out the same lines every frame, so each answer is kept (``TextCache.wraps``)."""
    key = (text, int(size), int(width), bool(bold))
    lines = cache.wraps.get(key)
    if lines is None:
        lines = cache.wraps[key] = _wrap(cache.font(size, bold), text, width)
        if len(cache.wraps) > cache.capacity:
            cache.wraps.pop(next(iter(cache.wraps)))  # the oldest
    return list(lines)


def _wrap(font: pygame.font.Font, text: str, width: int) -> list[str]:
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


def fit_text(cache: TextCache, text: str, size: int, width: int, bold: bool = False) -> str:
    """``text``, shortened with an ellipsis to at most ``width`` pixels (names in a narrow panel)."""
    font = cache.font(size, bold)
    if font.size(text)[0] <= width:
        return text
    while len(text) > 1 and font.size(text + "…")[0] > width:
        text = text[:-1]
    return text + "…"
