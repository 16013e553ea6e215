"""``FormWindow``: a window of labelled fields and buttons, laid out from measured text.

Used for the train scene's settings and the editor's Generate form. Labels are measured at
the current UI scale; the fields are placed in as many columns as the window's height needs,
and the window is never larger than the app's window.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import pygame
from pygame_gui.elements import UIButton, UILabel, UITextEntryLine, UIWindow

from app.widgets import WideDropDown

TITLE_BAR = 30


@dataclass
class Field:
    """One field: ``choices`` makes it a drop-down, else a text entry."""

    key: str
    label: str
    value: str
    choices: tuple[str, ...] | None = None
    tooltip: str | None = None


class FormWindow(UIWindow):
    """Fields in a grid of (label, input) columns, and a row of buttons under them."""

    def __init__(self, game, title: str, fields: list[Field], buttons: list[tuple[str, Callable[[dict[str, str]], None]]],
                 *, entry_width: int = 150, note: str = ""):
        """``buttons``: (label, action(values)) pairs; the window closes after an action that returns
        anything but ``False``. ``note``: one line of text above the buttons."""
        px, (w, h) = game.px, game.size
        font = game.text.font(px(16))
        pad, gap = px(10), px(8)
        row_h = font.get_linesize() + px(12)
        label_w = max(font.size(f.label)[0] for f in fields) + px(14)
        entry_w = max([px(entry_width)] + [font.size(c)[0] + px(44) for f in fields for c in (f.choices or ())])
        cell_w = label_w + entry_w + pad
        note_h = font.get_linesize() + gap if note else 0
        button_ws = [font.size(label)[0] + px(32) for label, _ in buttons]
        chrome = px(TITLE_BAR) + 2 * pad + row_h + gap + note_h + px(8)
        max_rows = max(1, (h - 2 * pad - chrome) // (row_h + gap))
        columns = max(1, math.ceil(len(fields) / max_rows))
        rows = math.ceil(len(fields) / columns)
        inner_w = max(columns * cell_w - pad, sum(button_ws) + gap * (len(buttons) - 1), font.size(note)[0] if note else 0)
        width = min(w - 2 * pad, inner_w + 2 * pad + px(6))
        height = min(h - 2 * pad, chrome + rows * (row_h + gap))
        rect = pygame.Rect(0, 0, width, height)
        rect.center = (w // 2, h // 2)
        super().__init__(rect, game.manager, window_display_title=title, always_on_top=True, resizable=False)
        self._args = (game, title, fields, buttons, entry_width, note)
        self.inputs: dict[str, UITextEntryLine | WideDropDown] = {}
        self.labels: list[UILabel] = []
        for i, f in enumerate(fields):
            col, row = divmod(i, rows)
            x, y = pad + col * cell_w, pad + row * (row_h + gap)
            label = UILabel(pygame.Rect(x, y, label_w, row_h), f.label, game.manager, container=self)
            label.text_horiz_alignment = "left"
            label.rebuild()
            self.labels.append(label)
            irect = pygame.Rect(x + label_w, y, entry_w, row_h)
            if f.choices:
                widget = WideDropDown(list(f.choices), f.value, irect, game.manager, container=self)
            else:
                widget = UITextEntryLine(irect, game.manager, container=self, initial_text=f.value)
            self.inputs[f.key] = widget
        inside_h = self.get_container().get_rect().height
        if note:
            self.note_label = UILabel(pygame.Rect(pad, inside_h - row_h - pad - note_h, inner_w, font.get_linesize()), note,
                                      game.manager, container=self)
        self.actions: dict[UIButton, Callable[[dict[str, str]], None]] = {}
        x = pad
        for (label, action), bw in zip(buttons, button_ws):
            button = UIButton(pygame.Rect(x, inside_h - row_h - pad, bw, row_h), label, game.manager, container=self,
                              object_id="#primary" if not self.actions else None)
            self.actions[button] = action
            x += bw + gap

    def button(self, label: str) -> UIButton:
        """The form's button showing ``label``."""
        for button in self.actions:
            if button.text == label:
                return button
        raise LookupError(f"no button {label!r}: {[b.text for b in self.actions]}")

    def values(self) -> dict[str, str]:
        """Every field's current text (a drop-down's chosen option)."""
        out = {}
        for key, widget in self.inputs.items():
            out[key] = widget.get_text() if isinstance(widget, UITextEntryLine) else widget.selected_option[0]
        return out

    def reopen(self, values: dict[str, str]) -> "FormWindow":
        """A new window like this one, showing ``values`` (after an action refused them)."""
        game, title, fields, buttons, entry_width, note = self._args
        fields = [Field(f.key, f.label, values.get(f.key, f.value), f.choices) for f in fields]
        return FormWindow(game, title, fields, buttons, entry_width=entry_width, note=note)
