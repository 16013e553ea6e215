"""``PlotPanel``: a small live line chart drawn with pygame, re-rendered at most every ``refresh`` s.

Each chart has its axes: the y range at the left, the episodes (1 … n) along the bottom. A
``robust`` chart scales y to the bulk of the values and draws the few beyond it on its edge (and
says how many), so a few −10 000 episodes do not flatten the rest into a line.

Drawing straight with pygame (no matplotlib) keeps a refresh under a millisecond, so the
plots never stall a frame; between refreshes the cached chart is blitted. The header (title
and value) is drawn every frame from what the caller passes, so it always shows the same
number as the panel beside it. Long series are reduced to one mean per pixel column.
"""

from __future__ import annotations

import time

import numpy as np
import pygame

from agents.curves import bulk_limits
from agents.study.stats import moving_average
from app.ui.text import TextCache, fit_text
from app.ui.theme import PANEL_BORDER, TEXT, TEXT_DIM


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
        robust: bool = False,
    ):
        """``robust``: scale the y axis to the bulk of the values (see ``y_limits``)."""
        self.title = title
        self.robust = robust
        self.colour = colour
        self.refresh = refresh
        self.y_range = y_range
        self.fmt = fmt
        self.smooth = smooth
        self._surface: pygame.Surface | None = None
        self._key: tuple | None = None
        self._drawn_at = -1e9
        self._labels: list[tuple[str, pygame.Rect]] = []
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
            self._surface = self._render(
                body.size, np.asarray(values, dtype=float), points, points_colour, text, font_px
            )
            self._key, self._n, self._drawn_at = key, n, now
            self.renders += 1
        if self._surface is not None and body.height > 0:
            surface.blit(self._surface, body.topleft)
            if text.record is not None:  # the axis labels, where they are on screen (the layout test)
                text.record.extend((label, rect.move(body.topleft)) for label, rect in self._labels)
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

    @staticmethod
    def min_height(text: TextCache, font_px: int) -> int:
        """The least height of a readable chart: its header, and a plot tall enough for the y axis's
        two labels one above the other with the episode axis below."""
        return text.font(font_px).get_linesize() + 3 * text.font(axis_px(font_px)).get_linesize() + 14

    def y_limits(self, values: np.ndarray) -> tuple[float, float]:
        """The y axis: ``y_range`` when set; else, with ``robust``, the bulk of the values
        (``agents.curves.bulk_limits``: within Tukey's outer fences), so a few outliers (an agent
        looping for 1000 steps) do not flatten the curve; else the values' whole range."""
        if self.y_range:
            return self.y_range
        if self.robust:  # the one rule of the saved plots/learning.png too
            return bulk_limits(values)
        lo, hi = float(values.min()), float(values.max())
        return (lo, hi) if hi > lo else (lo, lo + 1.0)

    def _render(self, size, values: np.ndarray, dots, points_colour, text, font_px) -> pygame.Surface:
        w, h = size
        surf = pygame.Surface((w, h))
        surf.fill((22, 25, 33))
        pygame.draw.rect(surf, PANEL_BORDER, (0, 0, w, h), 1)
        self._labels = []
        if len(values) < 2:
            return surf

        def label(words: str, pos, anchor: str = "topleft") -> None:
            rendered = text.render(words, axis, TEXT_DIM)
            rect = rendered.get_rect(**{anchor: (int(pos[0]), int(pos[1]))})
            surf.blit(rendered, rect)
            self._labels.append((words, rect))

        lo, hi = self.y_limits(values)
        off_scale = int(np.count_nonzero((values < lo) | (values > hi)))
        if self.robust:  # outliers sit on the edge and do not drag the smoothed line off the chart
            values = np.clip(values, lo, hi)
        # axes: the y range at the left (with the unit), the episodes along the bottom
        axis = axis_px(font_px)
        line_h = text.font(axis).get_linesize()
        bottom_label, top_label = _ticks(lo, hi)
        label_w = max(text.font(axis).size(top_label)[0], text.font(axis).size(bottom_label)[0]) + 4
        plot = pygame.Rect(6 + label_w, 6, w - 12 - label_w, h - 10 - line_h)
        if plot.width < 4 or plot.height < 4:
            return surf
        label(top_label, (plot.left - 3, plot.top - 2), "topright")
        label(bottom_label, (plot.left - 3, plot.bottom + 2), "bottomright")
        pygame.draw.line(surf, (70, 76, 94), (plot.left - 1, plot.top), (plot.left - 1, plot.bottom), 1)
        pygame.draw.line(surf, (70, 76, 94), (plot.left - 1, plot.bottom), (plot.right, plot.bottom), 1)
        label("episode 1", (plot.left, plot.bottom + 1))
        label(f"{len(values):,}", (plot.right, plot.bottom + 1), "topright")
        if self.robust and off_scale:
            # between the axis' two labels, shorter in a narrow plot, left out when even that is too wide
            left = plot.left + text.font(axis).size("episode 1")[0] + 2
            right = plot.right - text.font(axis).size(f"{len(values):,}")[0] - 2
            for words in (f"{off_scale} off the scale, drawn at its edge", f"{off_scale} off the scale"):
                if text.font(axis).size(words)[0] <= right - left:
                    label(words, ((left + right) // 2, plot.bottom + 1), "midtop")
                    break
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


def axis_px(font_px: int) -> int:
    """The axis labels' size for a chart whose header is ``font_px``."""
    return max(8, int(font_px * 0.85))


def _ticks(lo: float, hi: float) -> tuple[str, str]:
    """The y axis's two labels in one style: thousands as k for both when either is that large
    (−12k … −7k, not −11k … −7555), whole numbers otherwise; never "-0"."""
    if max(abs(lo), abs(hi)) >= 10_000:
        return tuple(f"{round(v / 1000) + 0:.0f}k".replace("-0k", "0k") for v in (lo, hi))
    return tuple("0" if f"{v:.0f}" == "-0" else f"{v:.0f}" for v in (lo, hi))
