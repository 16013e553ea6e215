"""``PlotPanel``: a small live line chart drawn with pygame, re-rendered at most every ``refresh`` s.

Drawing straight with pygame (no matplotlib) keeps a refresh under a millisecond, so the
plots never stall a frame; between refreshes the cached chart is blitted. The header (title
and value) is drawn every frame from what the caller passes, so it always shows the same
number as the panel beside it. Long series are reduced to one mean per pixel column.
"""

from __future__ import annotations

import time

import numpy as np
import pygame

from agents.study.stats import moving_average
from app.widgets import PANEL_BORDER, TEXT, TEXT_DIM, TextCache, fit_text


def column_means(values: np.ndarray, columns: int) -> np.ndarray:
    """``values`` reduced to at most ``columns`` points (the mean of each bucket)."""
    n = len(values)
    if n <= columns:
        return values
    edges = np.linspace(0, n, columns + 1).astype(int)
    sums = np.add.reduceat(values, edges[:-1])
    return sums / np.maximum(np.diff(edges), 1)


class PlotPanel:
    """One live chart: a title, the latest value, a raw series and an optional smoothed line."""

    def __init__(
        self,
        title: str,
        colour,
        refresh: float = 0.5,
        y_range: tuple[float, float] | None = None,
        fmt: str = "{:.0f}",
        smooth: int = 0,
    ):
        self.title = title
        self.colour = colour
        self.refresh = refresh
        self.y_range = y_range
        self.fmt = fmt
        self.smooth = smooth
        self._surface: pygame.Surface | None = None
        self._key: tuple | None = None
        self._drawn_at = -1e9
        self.renders = 0

    def draw(
        self,
        surface: pygame.Surface,
        rect: pygame.Rect,
        values,
        text: TextCache,
        font_px: int,
        now: float | None = None,
        *,
        title: str | None = None,
        value: str | None = None,
        points=None,
        points_colour=(255, 90, 90),
    ) -> None:
        """Blit the chart into ``rect``; the chart is re-rendered when the data changed and ``refresh`` s
        passed, the header every frame. ``points``: (x, y) pairs (episode, value) drawn as dots on top."""
        now = time.perf_counter() if now is None else now
        n = len(values)
        header_h = text.font(font_px).get_linesize()
        body = pygame.Rect(rect.x, rect.y + header_h, rect.width, rect.height - header_h)
        points = list(points or [])
        key = (body.size, font_px, len(points))
        stale = self._surface is None or key != self._key
        if not stale and n != self._n and now - self._drawn_at >= self.refresh:
            stale = True
        if stale and body.width > 0 and body.height > 0:
            self._surface = self._render(body.size, np.asarray(values, dtype=float), points, points_colour)
            self._key, self._n, self._drawn_at = key, n, now
            self.renders += 1
        if self._surface is not None and body.height > 0:
            surface.blit(self._surface, body.topleft)
        title = self.title if title is None else title
        if value is None:
            value = (
                self.fmt.format(
                    moving_average(np.asarray(values, float), self.smooth)[-1] if self.smooth else values[-1]
                )
                if n
                else ""
            )
        value_w = text.font(font_px, True).size(value)[0] if value else 0
        room = rect.width - value_w - 12
        text.draw(
            surface,
            fit_text(text, title, font_px, room) if room > 20 else "",
            (rect.x + 2, rect.y),
            font_px,
            TEXT_DIM,
        )
        if value:
            text.draw(surface, value, (rect.right - 2, rect.y), font_px, TEXT, bold=True, anchor="topright")

    def _render(self, size, values: np.ndarray, dots, points_colour) -> pygame.Surface:
        w, h = size
        surf = pygame.Surface((w, h))
        surf.fill((22, 25, 33))
        pygame.draw.rect(surf, PANEL_BORDER, (0, 0, w, h), 1)
        plot = pygame.Rect(6, 6, w - 12, h - 12)
        if plot.width < 4 or plot.height < 4 or len(values) < 2:
            return surf
        lo, hi = self.y_range if self.y_range else (float(values.min()), float(values.max()))
        if hi <= lo:
            hi = lo + 1.0
        if lo < 0 < hi:
            zero_y = plot.bottom - (0 - lo) / (hi - lo) * plot.height
            pygame.draw.line(surf, (60, 66, 82), (plot.left, zero_y), (plot.right, zero_y), 1)

        def points(series: np.ndarray):
            series = column_means(series, plot.width)
            xs = plot.left + np.linspace(0, plot.width - 1, len(series))
            ys = plot.bottom - 1 - (np.clip(series, lo, hi) - lo) / (hi - lo) * (plot.height - 1)
            return list(zip(xs.tolist(), ys.tolist()))

        if self.smooth:
            faint = tuple(int(c * 0.45) for c in self.colour)
            pygame.draw.lines(surf, faint, False, points(values), 1)
            pygame.draw.lines(surf, self.colour, False, points(moving_average(values, self.smooth)), 2)
        else:
            pygame.draw.lines(surf, self.colour, False, points(values), 2)
        if dots:  # x is the episode count after which the point was measured
            xy = [
                (
                    plot.left + (min(x, len(values)) - 1) / max(len(values) - 1, 1) * (plot.width - 1),
                    plot.bottom - 1 - (min(max(y, lo), hi) - lo) / (hi - lo) * (plot.height - 1),
                )
                for x, y in dots
            ]
            if len(xy) > 1:
                pygame.draw.lines(surf, points_colour, False, xy, 2)
            for x, y in xy:
                pygame.draw.circle(surf, points_colour, (int(x), int(y)), 3)
        return surf
