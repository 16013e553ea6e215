"""``ChoiceDialog``: the one modal window of the app, sized from its measured text.

pygame-gui's message and confirmation windows have fixed button sizes, which clip their
labels at 1.5x and 2x; this window measures its text and buttons at the current UI scale,
so it fits at every scale, and takes any number of choices (Save / Discard / Cancel).
"""

from __future__ import annotations

import html
import math
from typing import Callable

import pygame
from pygame_gui.elements import UIButton, UITextBox, UIWindow

from app.ui.text import TextCache, wrap_text

#: Base (1x) sizes of the dialog's parts.
DIALOG_WIDTH = 560
BUTTON_HEIGHT = 34
PAD = 12
#: Height of pygame-gui's window title bar at 1x (its theme default, 28 px, scaled with the font).
TITLE_BAR = 30
#: pygame-gui's text boxes space their lines at this many times the font's line size (the
#: theme's ``line_spacing`` default); measuring with 1.0 left a 1x dialog a line short.
TEXT_BOX_LINE_SPACING = 1.25

Choice = tuple[str, "Callable[[], None] | None"]


def app_wording(message: str) -> str:
    """An agents error as the app says it (the command-line flag it suggests has a GUI equivalent)."""
    return message.replace(
        "or use --obs local", "or train with local observations on a maze family (train view, Settings…)"
    )


class ChoiceDialog(UIWindow):
    """A blocking window with a message and one button per choice (the last one is the Esc answer)."""

    def __init__(self, game, text: str, choices: list[Choice], title: str, *, primary: int | None = None):
        """``choices`` are (label, action) pairs left to right; ``primary`` is the highlighted one."""
        px, w, h = game.px, game.size[0], game.content_bottom  # windows stay above the message line
        font_px, pad = px(16), px(PAD)
        text_cache: TextCache = game.text
        font = text_cache.font(font_px)
        button_h = px(BUTTON_HEIGHT)
        labels = [label for label, _ in choices]
        button_ws = [font.size(label)[0] + 2 * px(16) for label in labels]
        buttons_w = sum(button_ws) + pad * (len(button_ws) - 1)
        width = min(w - 2 * pad, max(px(DIALOG_WIDTH), buttons_w + 2 * pad + px(8)))
        inside_w = width - px(8)  # the window's border
        rows = self._button_rows(button_ws, inside_w - 2 * pad, pad)
        inner = inside_w - 2 * pad - px(20)  # the text box's own padding and a scroll bar's room
        lines = wrap_text(text_cache, text, font_px, inner)
        line_h = math.ceil(font.get_linesize() * TEXT_BOX_LINE_SPACING)
        text_h = len(lines) * line_h + px(20)
        buttons_h = len(rows) * (button_h + pad)
        height = min(px(TITLE_BAR) + pad + text_h + pad + buttons_h + px(8), h - 2 * pad)
        rect = pygame.Rect(0, 0, width, height)
        rect.center = (w // 2, h // 2)
        super().__init__(rect, game.manager, window_display_title=title, always_on_top=True, resizable=False)
        self.set_blocking(True)
        self.message = text
        inside_w = self.get_container().get_rect().width
        inside_h = self.get_container().get_rect().height
        box_h = max(line_h + px(8), inside_h - buttons_h - 2 * pad)
        escaped = html.escape(text, quote=False).replace("\n", "<br>")
        self.text_block = UITextBox(
            escaped, pygame.Rect(pad, pad, inside_w - 2 * pad, box_h), game.manager, container=self
        )
        self.choices: dict[UIButton, Callable[[], None] | None] = {}
        self.buttons: list[UIButton] = []
        y = inside_h - buttons_h
        index = 0
        for row in rows:  # each row right-aligned, the last choice (Cancel) bottom right
            x = inside_w - pad - (sum(button_ws[i] for i in row) + pad * (len(row) - 1))
            for i in row:
                label, action = choices[i]
                object_id = "#primary" if i == primary else None
                button = UIButton(
                    pygame.Rect(x, y, button_ws[i], button_h),
                    label,
                    game.manager,
                    container=self,
                    object_id=object_id,
                )
                self.choices[button] = action
                self.buttons.append(button)
                x += button_ws[i] + pad
                index += 1
            y += button_h + pad
        self.cancel_action = choices[-1][1]

    @staticmethod
    def _button_rows(widths: list[int], room: int, gap: int) -> list[list[int]]:
        """Indices of the buttons on each row: as many as fit side by side, in order."""
        rows: list[list[int]] = [[]]
        used = 0
        for i, width in enumerate(widths):
            if rows[-1] and used + gap + width > room:
                rows.append([])
                used = 0
            used += width + (gap if rows[-1] else 0)
            rows[-1].append(i)
        return rows

    # pygame-gui's dialogs name their parts like this; the tests and older callers use the names.
    @property
    def confirmation_text(self) -> UITextBox:
        """The message (as ``UIConfirmationDialog`` calls it)."""
        return self.text_block

    @property
    def confirm_button(self) -> UIButton:
        """The first button (the action of a yes / no question)."""
        return self.buttons[0]

    @property
    def cancel_button(self) -> UIButton:
        """The last button (the answer Esc and the close box give)."""
        return self.buttons[-1]

    @property
    def dismiss_button(self) -> UIButton:
        """The only button of a message."""
        return self.buttons[-1]

    def button_labelled(self, label: str) -> UIButton:
        """The button showing ``label``."""
        for button in self.buttons:
            if button.text == label:
                return button
        raise LookupError(f"no button {label!r} in this dialog: {[b.text for b in self.buttons]}")


def fit_file_dialog(dialog, game) -> None:
    """Size pygame-gui's file dialog to the UI scale: its icon buttons, path line and OK / Cancel
    come at fixed 1x sizes that clip their text at 1.5x and 2x."""
    from pygame_gui.core.utility import translate

    px = game.px
    font = game.text.font(px(16))
    side = font.get_linesize() + px(8)
    gap, pad = px(4), px(10)
    cw, ch = dialog.get_container().get_size()
    x = pad
    for name in ("home_button", "delete_button", "parent_directory_button", "refresh_button"):
        button = getattr(dialog, name)
        button.set_dimensions((side, side))
        button.set_relative_position((x, pad))
        if button.visible:
            x += side + gap
    dialog.file_path_text_line.set_dimensions((cw - 2 * pad, side))
    dialog.file_path_text_line.set_relative_position((pad, pad + side + gap))
    list_top = pad + 2 * (side + gap)
    dialog.file_selection_list.set_relative_position((pad, list_top))
    dialog.file_selection_list.set_dimensions((cw - 2 * pad, ch - list_top - side - 2 * pad))
    # OK and Cancel again, at the scaled size, bottom right (the dialog compares events to these attributes)
    right = cw - pad
    for name, key in (("cancel_button", "pygame-gui.Cancel"), ("ok_button", "pygame-gui.OK")):
        old = getattr(dialog, name)
        width = font.size(translate(key))[0] + 2 * px(14)
        button = UIButton(
            pygame.Rect(right - width, ch - side - pad, width, side),
            key,
            game.manager,
            container=dialog,
            object_id=old.object_ids[-1] if old.object_ids else None,
        )
        if not old.is_enabled:
            button.disable()
        old.kill()
        setattr(dialog, name, button)
        right -= width + pad
