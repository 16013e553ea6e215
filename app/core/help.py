"""The F1 help: every key with a sentence on what it does, laid out to fit the window.

The global keys come first, then the scene's. Explanations wrap in their column; when one
column is too tall the entries flow into two, and when two are still too tall the text gets
smaller (down to ``SMALLEST`` of the body size); past that the help is cut into as few pages
as it takes, each at the largest size that keeps to that many (Right / Left turn them), so
nothing is ever clipped. The footer has its own row
below the last entry. ``help_pages`` only measures (the layout test reads it); ``draw_help``
draws the page asked for. Both take a ``Canvas`` and the sections (``help_sections``), not the game.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import pygame

from app.core.keys import GLOBAL_KEYS
from app.core.overlays import Canvas
from app.ui.text import wrap_text
from app.ui.theme import ACCENT, PANEL_BORDER, SIZE_BODY, SIZE_HEAD, TEXT, TEXT_DIM

FOOTER = "press any key to close"
#: The smallest text the help shrinks to (of the body size) before it is cut into pages.
SMALLEST = 0.66
#: Keys that turn the pages (the others close the help).
NEXT_KEYS = (pygame.K_RIGHT, pygame.K_PAGEDOWN)
PREVIOUS_KEYS = (pygame.K_LEFT, pygame.K_PAGEUP)


@dataclass
class HelpLayout:
    """Where each piece of the help goes: (text, size, bold, colour, rect), the box and the footer."""

    box: pygame.Rect
    pieces: list[tuple[str, int, bool, tuple, pygame.Rect]] = field(default_factory=list)
    footer: pygame.Rect | None = None
    size: int = 0
    columns: int = 1
    page: int = 0
    pages: int = 1


#: (heading, [(key, sentence)]) per section of the help.
Sections = list[tuple[str, list[tuple[str, str]]]]


def help_sections(scene) -> Sections:
    """(heading, [(key, sentence)]) for the global keys and those of ``scene`` (its ``title``
    and ``help_lines()``; None for none)."""
    sections = [("Keys everywhere", GLOBAL_KEYS.help_lines())]
    if scene is not None and scene.help_lines():
        sections.append((f"Keys in the {scene.title}", list(scene.help_lines())))
    return sections


def _blocks(canvas: Canvas, sections: Sections, size: int, col_w: int) -> list[tuple[int, list, bool]]:
    """(height, [(text, size, bold, colour, dx, dy)], is heading) per heading and entry, each kept whole."""
    text = canvas.text
    head = max(size + 2, int(size * SIZE_HEAD / SIZE_BODY))
    line_h = text.font(size).get_linesize()
    head_h = text.font(head, True).get_linesize() + canvas.px(4)
    key_w = max(text.font(size, True).size(k)[0] for _, entries in sections for k, _ in entries) + canvas.px(
        14
    )
    key_w = min(key_w, col_w // 3)
    blocks = []
    for heading, entries in sections:
        blocks.append((head_h, [(heading, head, True, ACCENT, 0, 0)], True))
        for key, sentence in entries:
            keys = wrap_text(text, key, size, key_w - canvas.px(8), True)
            words = wrap_text(text, sentence, size, col_w - key_w)
            rows = max(len(keys), len(words))
            parts = [(k, size, True, TEXT, 0, i * line_h) for i, k in enumerate(keys)]
            parts += [(w, size, False, TEXT_DIM, key_w, i * line_h) for i, w in enumerate(words)]
            blocks.append((rows * line_h + canvas.px(3), parts, False))
    return blocks


def _flow(
    canvas: Canvas,
    sections: Sections,
    size: int,
    columns: int,
    box: pygame.Rect,
    room_h: int,
    max_pages: int = 1,
) -> list[HelpLayout] | None:
    """The help at ``size`` in ``columns`` per page inside ``box`` (``room_h`` high for entries), on
    at most ``max_pages`` pages; None when it does not fit."""
    pad, gap = canvas.px(20), canvas.px(24)
    col_w = (box.width - 2 * pad - gap * (columns - 1)) // columns
    blocks = _blocks(canvas, sections, size, col_w)
    pages = [HelpLayout(box=pygame.Rect(box), size=size, columns=columns)]
    column, y = 0, 0
    for i, (height, parts, is_heading) in enumerate(blocks):
        need = height + (blocks[i + 1][0] if is_heading and i + 1 < len(blocks) else 0)  # no lone heading
        if y + need > room_h and y > 0:
            column, y = column + 1, 0
            if column >= columns:
                if len(pages) >= max_pages:
                    return None
                pages.append(HelpLayout(box=pygame.Rect(box), size=size, columns=columns, page=len(pages)))
                column = 0
        if y + height > room_h:
            return None  # one entry taller than the page
        x0 = box.x + pad + column * (col_w + gap)
        for piece, psize, bold, colour, dx, dy in parts:
            w, h = canvas.text.font(psize, bold).size(piece)
            pages[-1].pieces.append(
                (piece, psize, bold, colour, pygame.Rect(x0 + dx, box.y + pad + y + dy, w, h))
            )
        y += height
    for page in pages:
        page.pages = len(pages)
    return pages


def footer_text(layout: HelpLayout) -> str:
    """What the footer says: how to close, and how to turn the pages when there are several."""
    if layout.pages == 1:
        return FOOTER
    return f"page {layout.page + 1} of {layout.pages}: Right / Left turn the pages, any other key closes"


def help_pages(canvas: Canvas, sections: Sections) -> list[HelpLayout]:
    """The help's pages: one when it fits at some size down to ``SMALLEST``, else as few as it
    takes, at the largest size that keeps to that many. Each box is shrunk to what its page
    uses and centred."""
    w, h = canvas.size[0], canvas.content_bottom
    margin, pad = canvas.px(10), canvas.px(20)
    box = pygame.Rect(margin, margin, w - 2 * margin, h - 2 * margin)
    box.width = min(box.width, canvas.px(1000))
    box.centerx = w // 2
    base = canvas.px(SIZE_BODY)
    sizes = sorted({max(10, int(base * f)) for f in (1.0, 0.9, 0.8, 0.72, SMALLEST)}, reverse=True)

    def room(size: int) -> int:
        return box.height - 2 * pad - canvas.text.font(max(10, size - 2)).get_linesize() - canvas.px(6)

    pages = None
    for size in sizes:
        for columns in (1, 2):
            pages = _flow(canvas, sections, size, columns, box, room(size))
            if pages is not None:
                break
        if pages is not None:
            break
    # too much for one page: the fewest pages, each at the largest size that keeps to that many
    for max_pages in range(2, 51):
        if pages is not None:
            break
        for size in sizes:
            pages = _flow(canvas, sections, size, 2, box, room(size), max_pages=max_pages)
            if pages is not None:
                break
    if pages is None:  # an entry taller than the window (a tiny window): the smallest, one per page
        pages = _flow(canvas, sections, sizes[-1], 1, box, 10**6)
    for layout in pages:
        _finish(canvas, layout, box, h, pad)
    return pages


def _finish(canvas: Canvas, layout: HelpLayout, box: pygame.Rect, h: int, pad: int) -> None:
    """Shrink the page's box to what it uses, centre it, and place its footer below the entries."""
    bottom = max(rect.bottom for *_, rect in layout.pieces)
    footer_size = max(10, layout.size - 2)
    footer_h = canvas.text.font(footer_size).get_linesize()
    layout.box.height = min(box.height, bottom - box.y + canvas.px(6) + footer_h + pad)
    shift = (h - layout.box.height) // 2 - layout.box.y
    layout.box.y += shift
    layout.pieces = [(t, s, b, c, r.move(0, shift)) for t, s, b, c, r in layout.pieces]
    fw = canvas.text.font(footer_size).size(footer_text(layout))[0]
    layout.footer = pygame.Rect(
        layout.box.centerx - fw // 2, layout.box.bottom - pad // 2 - footer_h, fw, footer_h
    )


def help_layout(canvas: Canvas, sections: Sections, page: int) -> HelpLayout:
    """Page ``page`` of the help (kept within the pages)."""
    pages = help_pages(canvas, sections)
    return pages[min(max(page, 0), len(pages) - 1)]


def turn_page(canvas: Canvas, sections: Sections, page: int, key: int) -> int | None:
    """Right / Left (Page Down / Up) turn the help's pages: the new page, or None when ``key``
    does not turn one (the help then closes)."""
    count = len(help_pages(canvas, sections))
    if key in NEXT_KEYS and page + 1 < count:
        return page + 1
    if key in PREVIOUS_KEYS and page > 0:
        return page - 1
    return None


def draw_help(canvas: Canvas, sections: Sections, page: int) -> HelpLayout:
    """Shade the window and draw page ``page`` of the help (returns its layout)."""
    layout = help_layout(canvas, sections, page)
    screen = canvas.screen
    w, h = canvas.size
    shade = pygame.Surface((w, h), pygame.SRCALPHA)
    shade.fill((0, 0, 0, 200))
    screen.blit(shade, (0, 0))
    pygame.draw.rect(screen, (26, 30, 40), layout.box, border_radius=10)
    pygame.draw.rect(screen, PANEL_BORDER, layout.box, width=2, border_radius=10)
    for text, size, bold, colour, rect in layout.pieces:
        canvas.text.draw(screen, text, rect.topleft, size, colour, bold=bold)
    canvas.text.draw(screen, footer_text(layout), layout.footer.topleft, max(10, layout.size - 2), TEXT_DIM)
    return layout
