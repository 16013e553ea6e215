"""What the game draws over every scene: the message line, the busy box (the help is ``app.core.help``).

An overlay is handed a :class:`Canvas` (the window's surface, the text cache and the UI
scale), not the game: it draws what it is given and knows nothing of scenes or dialogs.
"""

from __future__ import annotations

from dataclasses import dataclass

import pygame

from app.ui.text import TextCache, fit_text, wrap_text
from app.ui.theme import ACCENT, BAD, SIZE_BODY, SIZE_HEAD, TEXT


@dataclass(frozen=True)
class Canvas:
    """Where an overlay draws: the window's surface, the text cache and the UI scale."""

    screen: pygame.Surface
    text: TextCache
    scale: float

    def px(self, value: float) -> int:
        """``value`` pixels at 1x, scaled by the UI scale."""
        return int(round(value * self.scale))

    @property
    def size(self) -> tuple[int, int]:
        """The window size in pixels."""
        return self.screen.get_size()

    @property
    def status_height(self) -> int:
        """Height of the message line at the bottom of the window; scenes lay out above it."""
        return self.text.font(self.px(SIZE_BODY)).get_linesize() + self.px(10)

    @property
    def content_bottom(self) -> int:
        """The y a scene's layout ends at (the message line is below it)."""
        return self.size[1] - self.status_height


#: A long message wraps over at most this many lines (the line grows upward over the scene).
MESSAGE_LINES = 3


def message_lines(canvas: Canvas, text: str) -> list[str]:
    """``text`` wrapped to the window's width in at most ``MESSAGE_LINES`` lines (an ellipsis
    ends the last only when even they cannot hold it)."""
    size, width = canvas.px(SIZE_BODY), canvas.size[0] - canvas.px(24)
    lines = wrap_text(canvas.text, text, size, width)
    if len(lines) > MESSAGE_LINES:
        lines = lines[: MESSAGE_LINES - 1] + [
            fit_text(canvas.text, " ".join(lines[MESSAGE_LINES - 1 :]), size, width)
        ]
    return [fit_text(canvas.text, line, size, width) for line in lines]


def draw_message_line(canvas: Canvas, text: str, error: bool) -> None:
    """The message line at the bottom of the window; a long message (a path in an error) wraps,
    the line growing upward over the scene for the seconds it is shown, never cut at the edge."""
    size = canvas.px(SIZE_BODY)
    cache, screen = canvas.text, canvas.screen
    colour = BAD if error else TEXT
    lines = message_lines(canvas, text)
    w, h = canvas.size
    line_h = cache.font(size).get_linesize()
    status_height = max(canvas.status_height, len(lines) * line_h + canvas.px(10))
    back = pygame.Rect(0, h - status_height, w, status_height)
    pygame.draw.rect(screen, (10, 12, 16), back)
    pygame.draw.line(screen, BAD if error else ACCENT, back.topleft, back.topright, 2)
    y = back.centery - len(lines) * line_h // 2
    for line in lines:
        surf = cache.render(line, size, colour)
        screen.blit(surf, surf.get_rect(midtop=(w // 2, y)))
        y += line_h


def draw_busy(canvas: Canvas, text: str) -> None:
    """``text`` in a box over the window, shown at once (the frame loop waits while a scene is built)."""
    w, h = canvas.size
    screen, cache = canvas.screen, canvas.text
    shade = pygame.Surface((w, h), pygame.SRCALPHA)
    shade.fill((0, 0, 0, 160))
    screen.blit(shade, (0, 0))
    surf = cache.render(text, canvas.px(SIZE_HEAD), TEXT)
    box = surf.get_rect(center=(w // 2, h // 2)).inflate(canvas.px(48), canvas.px(32))
    pygame.draw.rect(screen, (26, 30, 40), box, border_radius=10)
    pygame.draw.rect(screen, ACCENT, box, width=2, border_radius=10)
    screen.blit(surf, surf.get_rect(center=box.center))
    if cache.record is not None:
        cache.record.append((text, box))
    pygame.display.flip()
