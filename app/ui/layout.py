"""Placing widgets from measured sizes: rows that wrap at the edge of their area."""

from __future__ import annotations

import pygame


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


def rows_needed(width: int, widths: list[int], gap: int, x: int = 0) -> int:
    """How many rows a ``FlowLayout`` of ``width`` pixels, already at ``x``, needs for ``widths``."""
    flow = FlowLayout(pygame.Rect(0, 0, width, 1), 1, gap)
    flow.x = x
    for w in widths:
        flow.next(w)
    return (flow.y - flow.rect.y) // (1 + gap) + 1
