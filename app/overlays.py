"""What the game draws over every scene: the message line and the help overlay."""

from __future__ import annotations

import pygame

from app.widgets import ACCENT, BAD, PANEL_BORDER, SIZE_BODY, SIZE_HEAD, TEXT, TEXT_DIM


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


def draw_help(game) -> None:
    """The help overlay: every key, the global ones first, then the scene's."""
    from app.game import GLOBAL_KEYS

    w, h = game.size
    shade = pygame.Surface((w, h), pygame.SRCALPHA)
    shade.fill((0, 0, 0, 200))
    game.screen.blit(shade, (0, 0))
    lines = [("", "Keys everywhere")] + list(GLOBAL_KEYS)
    if game.scene is not None:
        lines += [("", f"Keys in the {game.scene.title}")] + list(game.scene.help_lines())
    size = game.px(SIZE_BODY)
    line_h = int(size * 1.55)
    key_w = max(game.text.font(size, True).size(k)[0] for k, _ in lines) + game.px(24)
    text_w = max(game.text.font(size).size(t)[0] for _, t in lines)
    box = pygame.Rect(
        0, 0, min(w - 20, key_w + text_w + game.px(60)), min(h - 20, line_h * (len(lines) + 2) + game.px(20))
    )
    box.center = (w // 2, h // 2)
    pygame.draw.rect(game.screen, (26, 30, 40), box, border_radius=10)
    pygame.draw.rect(game.screen, PANEL_BORDER, box, width=2, border_radius=10)
    x, y = box.x + game.px(30), box.y + game.px(20)
    for key, text in lines:
        if not key:
            game.text.draw(game.screen, text, (x, y), game.px(SIZE_HEAD), ACCENT, bold=True)
        else:
            game.text.draw(game.screen, key, (x, y), size, TEXT, bold=True)
            game.text.draw(game.screen, text, (x + key_w, y), size, TEXT_DIM)
        y += line_h
    game.text.draw(
        game.screen,
        "press any key to close",
        (box.centerx, box.bottom - game.px(12)),
        game.px(15),
        TEXT_DIM,
        anchor="midbottom",
    )
