"""The F1 help: every key with a sentence on what it does, laid out to fit the window.

The global keys come first, then the scene's. Explanations wrap in their column; when one
column is too tall the entries flow into two, and when two are still too tall the text gets
smaller, so nothing is clipped at 2x on 1280 x 800. The footer ("press any key to close") has
its own row below the last entry. ``help_layout`` only measures (the layout test reads it);
``draw_help`` draws what it measured.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import pygame

from app.widgets import ACCENT, PANEL_BORDER, SIZE_BODY, SIZE_HEAD, TEXT, TEXT_DIM, wrap_text

FOOTER = "press any key to close"


@dataclass
class HelpLayout:
    """Where each piece of the help goes: (text, size, bold, colour, rect), the box and the footer."""

    box: pygame.Rect
    pieces: list[tuple[str, int, bool, tuple, pygame.Rect]] = field(default_factory=list)
    footer: pygame.Rect | None = None
    size: int = 0
    columns: int = 1


def help_sections(game) -> list[tuple[str, list[tuple[str, str]]]]:
    """(heading, [(key, sentence)]) for the global keys and the scene's."""
    from app.game import GLOBAL_KEYS

    sections = [("Keys everywhere", list(GLOBAL_KEYS))]
    if game.scene is not None and game.scene.help_lines():
        sections.append((f"Keys in the {game.scene.title}", list(game.scene.help_lines())))
    return sections


def _flow(game, sections, size: int, columns: int, box: pygame.Rect, room_h: int) -> HelpLayout | None:
    """The help at ``size`` in ``columns`` inside ``box`` (``room_h`` high for entries); None when it does not fit."""
    text = game.text
    pad, gap = game.px(20), game.px(24)
    head = max(size + 2, int(size * SIZE_HEAD / SIZE_BODY))
    line_h = text.font(size).get_linesize()
    head_h = text.font(head, True).get_linesize() + game.px(4)
    col_w = (box.width - 2 * pad - gap * (columns - 1)) // columns
    key_w = max(text.font(size, True).size(k)[0] for _, entries in sections for k, _ in entries) + game.px(14)
    key_w = min(key_w, col_w // 3)
    blocks = []  # (height, [(text, size, bold, colour, dx, dy)]) kept whole within a column
    for heading, entries in sections:
        blocks.append((head_h, [(heading, head, True, ACCENT, 0, 0)], True))
        for key, sentence in entries:
            keys = wrap_text(text, key, size, key_w - game.px(8), True)
            words = wrap_text(text, sentence, size, col_w - key_w)
            rows = max(len(keys), len(words))
            parts = [(k, size, True, TEXT, 0, i * line_h) for i, k in enumerate(keys)]
            parts += [(w, size, False, TEXT_DIM, key_w, i * line_h) for i, w in enumerate(words)]
            blocks.append((rows * line_h + game.px(3), parts, False))
    layout = HelpLayout(box=pygame.Rect(box), size=size, columns=columns)
    column, y = 0, 0
    for i, (height, parts, is_heading) in enumerate(blocks):
        need = height + (blocks[i + 1][0] if is_heading and i + 1 < len(blocks) else 0)  # no lone heading
        if y + need > room_h and y > 0:
            column, y = column + 1, 0
            if column >= columns:
                return None
        if y + height > room_h:
            return None
        x0 = box.x + pad + column * (col_w + gap)
        for piece, psize, bold, colour, dx, dy in parts:
            rect = text.font(psize, bold).size(piece)
            layout.pieces.append(
                (piece, psize, bold, colour, pygame.Rect(x0 + dx, box.y + pad + y + dy, rect[0], rect[1]))
            )
        y += height
    return layout


def help_layout(game) -> HelpLayout:
    """The largest text (down to two thirds of the body size) and fewest columns that fit the window."""
    w, h = game.size[0], game.content_bottom
    margin, pad = game.px(10), game.px(20)
    box = pygame.Rect(margin, margin, w - 2 * margin, h - 2 * margin)
    box.width = min(box.width, game.px(1000))
    box.centerx = w // 2
    sections = help_sections(game)
    base = game.px(SIZE_BODY)
    sizes = sorted({max(10, int(base * f)) for f in (1.0, 0.9, 0.8, 0.72, 0.66)}, reverse=True)
    layout = None
    for size in sizes:
        footer_h = game.text.font(max(10, size - 2)).get_linesize()
        room_h = box.height - 2 * pad - footer_h - game.px(6)
        for columns in (1, 2):
            layout = _flow(game, sections, size, columns, box, room_h)
            if layout is not None:
                break
        if layout is not None:
            break
    if layout is None:  # the smallest window and scale: the last try, cut at the box's bottom
        size = sizes[-1]
        footer_h = game.text.font(max(10, size - 2)).get_linesize()
        layout = _flow(game, sections, size, 2, box, 10**6)
        layout.pieces = [p for p in layout.pieces if p[4].bottom <= box.bottom - pad - footer_h]
    # shrink the box to what is used
    bottom = max(rect.bottom for *_, rect in layout.pieces)
    footer_size = max(10, layout.size - 2)
    footer_h = game.text.font(footer_size).get_linesize()
    layout.box.height = min(box.height, bottom - box.y + game.px(6) + footer_h + pad)
    shift = (h - layout.box.height) // 2 - layout.box.y
    layout.box.y += shift
    layout.pieces = [(t, s, b, c, r.move(0, shift)) for t, s, b, c, r in layout.pieces]
    fw = game.text.font(footer_size).size(FOOTER)[0]
    layout.footer = pygame.Rect(
        layout.box.centerx - fw // 2, layout.box.bottom - pad // 2 - footer_h, fw, footer_h
    )
    return layout


def draw_help(game) -> HelpLayout:
    """Shade the window and draw the help (returns its layout)."""
    layout = help_layout(game)
    w, h = game.size
    shade = pygame.Surface((w, h), pygame.SRCALPHA)
    shade.fill((0, 0, 0, 200))
    game.screen.blit(shade, (0, 0))
    pygame.draw.rect(game.screen, (26, 30, 40), layout.box, border_radius=10)
    pygame.draw.rect(game.screen, PANEL_BORDER, layout.box, width=2, border_radius=10)
    for text, size, bold, colour, rect in layout.pieces:
        game.text.draw(game.screen, text, rect.topleft, size, colour, bold=bold)
    game.text.draw(game.screen, FOOTER, layout.footer.topleft, max(10, layout.size - 2), TEXT_DIM)
    game.help_drawn = layout
    return layout
