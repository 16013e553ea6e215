"""What the game draws over every scene: the message line and the help overlay."""

from __future__ import annotations

import pygame

from app.widgets import ACCENT, BAD, SIZE_BODY, SIZE_HEAD, TEXT


def draw_message_line(game, text: str, error: bool) -> None:
    """The message line at the bottom of the window (a long message is shortened, never drawn off it)."""
    size = game.px(SIZE_BODY)
    surf = game.text.render(text, size, BAD if error else TEXT)
    w, h = game.size
    if surf.get_width() > w - game.px(24):  # a long message is shortened, never drawn off the window
        while len(text) > 4 and game.text.font(size).size(text + "…")[0] > w - game.px(24):
            text = text[:-1]
        surf = game.text.render(text + "…", size, BAD if error else TEXT)
    rect = surf.get_rect(center=(w // 2, h - game.status_height // 2))
    back = pygame.Rect(0, h - game.status_height, w, game.status_height)
    pygame.draw.rect(game.screen, (10, 12, 16), back)
    pygame.draw.line(game.screen, BAD if error else ACCENT, back.topleft, back.topright, 2)
    game.screen.blit(surf, rect)


def draw_busy(game, text: str) -> None:
    """``text`` in a box over the window, shown at once (the frame loop waits while a scene is built)."""
    w, h = game.size
    shade = pygame.Surface((w, h), pygame.SRCALPHA)
    shade.fill((0, 0, 0, 160))
    game.screen.blit(shade, (0, 0))
    surf = game.text.render(text, game.px(SIZE_HEAD), TEXT)
    box = surf.get_rect(center=(w // 2, h // 2)).inflate(game.px(48), game.px(32))
    pygame.draw.rect(game.screen, (26, 30, 40), box, border_radius=10)
    pygame.draw.rect(game.screen, ACCENT, box, width=2, border_radius=10)
    game.screen.blit(surf, surf.get_rect(center=box.center))
    if game.text.record is not None:
        game.text.record.append((text, box))
    pygame.display.flip()


def draw_help(game) -> None:
    """The help overlay (``app.help_overlay``): every key with a sentence, fitted to the window."""
    from app.help_overlay import draw_help as draw

    draw(game)
