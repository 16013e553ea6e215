"""``TextPanel``: a side panel laid out from measured text, one line under the other.

A scene fills a panel with lines (text with an optional right-hand value, colour swatches,
blocks it draws itself) every frame; the panel measures each at the current UI scale, wraps
what is too wide and, when the lines are taller than the panel, shows as many whole lines as
fit from a scroll offset the mouse wheel moves, with a "more" marker. No line is ever cut
by the panel's edge and no two lines overlap, at any scale and window size.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import pygame

from app.ui.text import TextCache, fit_text, wrap_text
from app.ui.theme import PANEL_BG, PANEL_BORDER, TEXT, TEXT_DIM


def _lines(n: int) -> str:
    """ "1 more line", "3 more lines"."""
    return f"{n} more line" + ("" if n == 1 else "s")


def draw_panel(surface: pygame.Surface, rect: pygame.Rect, radius: int = 6) -> None:
    """A filled rounded panel with a thin border."""
    pygame.draw.rect(surface, PANEL_BG, rect, border_radius=radius)
    pygame.draw.rect(surface, PANEL_BORDER, rect, width=1, border_radius=radius)


@dataclass
class Line:
    """One row of a panel: text, an optional right-aligned value, an optional colour swatch."""

    text: str
    size: int
    colour: tuple = TEXT
    bold: bool = False
    right: str = ""
    right_colour: tuple = TEXT
    indent: int = 0
    swatches: list[tuple[tuple, str]] = field(default_factory=list)
    """(colour, label) pairs drawn left to right (a legend row) instead of ``text``."""
    draw: Callable[[pygame.Surface, pygame.Rect], None] | None = None
    """A block the scene draws itself into the row's rect (a colour bar); ``height`` is then its height."""
    height: int = 0
    gap_after: int = 0


class TextPanel:
    """Lines stacked in a rect, wrapped to its width, scrolled by whole lines when too tall."""

    def __init__(self, text: TextCache, pad: int):
        self.text = text
        self.pad = pad
        self.lines: list[Line] = []
        self.scroll = 0
        self.rect = pygame.Rect(0, 0, 0, 0)
        #: Lines hidden above and below after the last draw (a test and the "more" marker read them).
        self.hidden_above = 0
        self.hidden_below = 0
        #: Text size of the "more above / below" markers (0: the last line's size).
        self.marker_size = 0

    def begin(self, rect: pygame.Rect) -> None:
        """Start a new frame's lines for ``rect``."""
        self.rect = pygame.Rect(rect)
        self.lines = []

    def add(
        self,
        text: str,
        size: int,
        colour=TEXT,
        bold: bool = False,
        right: str = "",
        right_colour=TEXT,
        indent: int = 0,
        gap_after: int = 0,
    ) -> None:
        """A text line (wrapped when wider than the panel; ``right`` moves to its own line when it does not fit)."""
        width = self.rect.width - 2 * self.pad - indent
        font = self.text.font(size, bold)
        right_w = self.text.font(size, bold).size(right)[0] + self.pad if right else 0
        parts = wrap_text(self.text, text, size, width - right_w, bold) if text else [""]
        if right and font.size(parts[0])[0] + right_w > width:
            parts = wrap_text(self.text, text, size, width, bold)
            for part in parts:
                self.lines.append(Line(part, size, colour, bold, indent=indent))
            self.lines.append(
                Line(
                    "",
                    size,
                    colour,
                    bold,
                    right=right,
                    right_colour=right_colour,
                    indent=indent,
                    gap_after=gap_after,
                )
            )
            return
        for i, part in enumerate(parts):
            last = i == len(parts) - 1
            self.lines.append(
                Line(
                    part,
                    size,
                    colour,
                    bold,
                    right=right if i == 0 else "",
                    right_colour=right_colour,
                    indent=indent,
                    gap_after=gap_after if last else 0,
                )
            )

    def add_swatches(self, items: list[tuple[tuple, str]], size: int, gap_after: int = 0) -> None:
        """Colour squares with labels, wrapped over as many rows as the width needs (a legend)."""
        width = self.rect.width - 2 * self.pad
        row: list[tuple[tuple, str]] = []
        used = 0
        for colour, label in items:
            w = size + self.text.font(size).size(label)[0] + 2 * self.pad
            if row and used + w > width:
                self.lines.append(Line("", size, swatches=row))
                row, used = [], 0
            row.append((colour, label))
            used += w
        if row:
            self.lines.append(Line("", size, swatches=row, gap_after=gap_after))

    def add_block(
        self, height: int, draw: Callable[[pygame.Surface, pygame.Rect], None], gap_after: int = 0
    ) -> None:
        """A row of ``height`` pixels the caller draws (``draw(surface, rect)``)."""
        self.lines.append(Line("", 0, draw=draw, height=height, gap_after=gap_after))

    def line_height(self, line: Line) -> int:
        """Pixels the row takes, its gap included."""
        if line.draw is not None:
            return line.height + line.gap_after
        return self.text.font(line.size, line.bold).get_linesize() + line.gap_after

    def content_height(self) -> int:
        """Height of every line (what the panel would need to show them all)."""
        return sum(self.line_height(line) for line in self.lines) + 2 * self.pad

    def on_wheel(self, pos, dy: int) -> bool:
        """Scroll by whole lines when the wheel turns over the panel; True if it did."""
        if not self.rect.collidepoint(pos):
            return False
        self.scroll = max(0, self.scroll - int(dy))
        return True

    def _page_start(self, room: int) -> int:
        """The first line of the last page: scrolling further would only show empty space."""
        used, start = 0, len(self.lines)
        while start > 0:
            line = self.lines[start - 1]
            h = self.line_height(line) - (line.gap_after if start == len(self.lines) else 0)
            if used + h > room:
                break
            used += h
            start -= 1
        return min(start, max(len(self.lines) - 1, 0))

    def draw(self, surface: pygame.Surface, background: bool = True) -> int:
        """Draw the lines that fit from the scroll offset; returns the y below the last drawn line.

        A panel too short for a marker above, one line and a marker below shows one marker that
        says both (two markers drawn over each other said nothing)."""
        if background:
            draw_panel(surface, self.rect)
        x0, y = self.rect.x + self.pad, self.rect.y + self.pad
        bottom = self.rect.bottom - self.pad
        marker_size = self.marker_size or (self.lines[-1].size if self.lines and self.lines[-1].size else 14)
        marker_h = self.text.font(marker_size).get_linesize()
        total = len(self.lines)
        if self.content_height() <= self.rect.height:
            self.scroll = 0
            for line in self.lines:
                self._draw_line(surface, line, x0, y)
                y += self.line_height(line)
            self.hidden_above = self.hidden_below = 0
            return y
        first_h = min((self.line_height(line) for line in self.lines), default=marker_h)
        two_markers = bottom - y >= 2 * marker_h + first_h
        self.scroll = max(0, min(self.scroll, self._page_start(bottom - y - marker_h)))
        start = self.scroll
        self.hidden_above = start
        if start > 0 and two_markers:
            self._marker(surface, f"{_lines(start)} above: scroll up", (x0, y), marker_size)
            y += marker_h
        index = start
        limit = bottom - marker_h
        while index < total:
            line = self.lines[index]
            h = self.line_height(line)
            last = index == total - 1
            if y + h - line.gap_after > (bottom if last and two_markers else limit):
                break
            self._draw_line(surface, line, x0, y)
            y += h
            index += 1
        self.hidden_below = total - index
        if start > 0 and not two_markers:
            below = f", {self.hidden_below} below" if self.hidden_below else ""
            self._marker(
                surface, f"{_lines(start)} above{below}: scroll", (x0, bottom - marker_h), marker_size
            )
        elif self.hidden_below:
            self._marker(
                surface,
                f"{_lines(self.hidden_below)} below: scroll down",
                (x0, bottom - marker_h),
                marker_size,
            )
        return y

    def _marker(self, surface: pygame.Surface, text: str, pos, size: int) -> None:
        width = self.rect.width - 2 * self.pad
        self.text.draw(surface, fit_text(self.text, text, size, width), pos, size, TEXT_DIM)

    def _draw_line(self, surface: pygame.Surface, line: Line, x: int, y: int) -> None:
        right_edge = self.rect.right - self.pad
        if line.draw is not None:
            line.draw(surface, pygame.Rect(x, y, right_edge - x, line.height))
            return
        if line.swatches:
            cx = x
            box = max(6, line.size - 2)
            line_h = self.text.font(line.size).get_linesize()
            for colour, label in line.swatches:
                pygame.draw.rect(surface, colour, (cx, y + (line_h - box) // 2, box, box), border_radius=3)
                rect = self.text.draw(surface, label, (cx + box + self.pad // 2, y), line.size, TEXT)
                cx = rect.right + self.pad
            return
        if line.text:
            self.text.draw(surface, line.text, (x + line.indent, y), line.size, line.colour, bold=line.bold)
        if line.right:
            self.text.draw(
                surface,
                line.right,
                (right_edge, y),
                line.size,
                line.right_colour,
                bold=line.bold,
                anchor="topright",
            )
