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
from pygame_gui.elements import UIButton, UIDropDownMenu, UILabel, UITextEntryLine, UIWindow

TITLE_BAR = 30


class SceneButton(UIButton):
    """A button whose tooltip waits until the pointer has moved once: at start the pointer
    rests wherever the window opened under it, and a tooltip there would cover the button's
    own label before the user did anything."""

    def while_hovering(self, time_delta: float, mouse_pos) -> None:
        """pygame-gui's hover, with the tooltip's clock held while the pointer has not moved."""
        manager = self.ui_manager
        if not getattr(manager, "pointer_moved", False):
            rest = getattr(manager, "pointer_rest", None)
            if rest is None:
                manager.pointer_rest = (int(mouse_pos[0]), int(mouse_pos[1]))
            elif rest != (int(mouse_pos[0]), int(mouse_pos[1])):
                manager.pointer_moved = True
            if not getattr(manager, "pointer_moved", False):
                self.hover_time = 0.0
        super().while_hovering(time_delta, mouse_pos)


class WideDropDown(UIDropDownMenu):
    """A drop-down whose open list is as wide as its button (pygame-gui leaves out the arrow's width)."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        expanded = self.menu_states["expanded"]
        original_start = expanded.start

        def start(should_rebuild: bool = True) -> None:
            original_start(should_rebuild)
            options = expanded.options_selection_list
            if options is not None:
                options.set_dimensions((self.relative_rect.width, options.relative_rect.height))

        expanded.start = start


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

    def __init__(
        self,
        game,
        title: str,
        fields: list[Field],
        buttons: list[tuple[str, Callable[[dict[str, str]], None]]],
        *,
        entry_width: int = 150,
    ):
        """``buttons``: (label, action(values)) pairs; the window closes after an action that returns
        anything but ``False`` (a refused value reopens it as it was)."""
        px, (w, h) = game.px, (game.size[0], game.content_bottom)  # windows stay above the message line
        font = game.text.font(px(16))
        pad, gap = px(10), px(6)
        row_h = font.get_linesize() + px(8)
        entry_w = max(
            [px(entry_width)] + [font.size(c)[0] + px(44) for f in fields for c in (f.choices or ())]
        )
        label_ws = [font.size(f.label)[0] + px(14) for f in fields]
        button_ws = [font.size(label)[0] + px(32) for label, _ in buttons]
        chrome_h = px(TITLE_BAR) + 3 * pad + row_h + px(8)
        room_w, room_h = w - 2 * pad - px(6) - 2 * pad, h - 2 * pad - chrome_h
        layout = self._choose_layout(label_ws, entry_w, row_h, gap, pad, room_w, room_h)
        stacked, columns, rows, col_ws = layout
        field_h = (2 * row_h if stacked else row_h) + gap
        inner_w = max(sum(col_ws) + pad * (columns - 1), sum(button_ws) + gap * (len(buttons) - 1))
        width = min(w - 2 * pad, inner_w + 2 * pad + px(6))
        height = min(h - 2 * pad, chrome_h + rows * field_h)
        rect = pygame.Rect(0, 0, width, height)
        rect.center = (w // 2, h // 2)
        super().__init__(rect, game.manager, window_display_title=title, always_on_top=True, resizable=False)
        self._args = (game, title, fields, buttons, entry_width)
        self.inputs: dict[str, UITextEntryLine | WideDropDown] = {}
        self.labels: list[UILabel] = []
        for i, f in enumerate(fields):
            col, row = divmod(i, rows)
            x, y = pad + sum(col_ws[:col]) + pad * col, pad + row * field_h
            label_w = col_ws[col] if stacked else col_ws[col] - entry_w
            label = UILabel(pygame.Rect(x, y, label_w, row_h), f.label, game.manager, container=self)
            label.text_horiz_alignment = "left"
            label.rebuild()
            self.labels.append(label)
            irect = (
                pygame.Rect(x, y + row_h, entry_w, row_h)
                if stacked
                else pygame.Rect(x + label_w, y, entry_w, row_h)
            )
            if f.choices:
                widget = WideDropDown(list(f.choices), f.value, irect, game.manager, container=self)
            else:
                widget = UITextEntryLine(irect, game.manager, container=self, initial_text=f.value)
            self.inputs[f.key] = widget
        inside_h = self.get_container().get_rect().height
        self.actions: dict[UIButton, Callable[[dict[str, str]], None]] = {}
        x = pad
        for (label, action), bw in zip(buttons, button_ws):
            button = UIButton(
                pygame.Rect(x, inside_h - row_h - pad, bw, row_h),
                label,
                game.manager,
                container=self,
                object_id="#primary" if not self.actions else None,
            )
            self.actions[button] = action
            x += bw + gap

    @staticmethod
    def _choose_layout(
        label_ws: list[int], entry_w: int, row_h: int, gap: int, pad: int, room_w: int, room_h: int
    ):
        """(stacked, columns, rows, column widths): labels beside their inputs in as few columns as
        fit, else labels above them; the first arrangement that fits the window wins."""
        n = len(label_ws)
        fallback = None
        for stacked in (False, True):
            field_h = (2 * row_h if stacked else row_h) + gap
            for columns in range(1, 5):
                rows = math.ceil(n / columns)
                col_ws = []
                for col in range(columns):
                    labels = label_ws[col * rows : (col + 1) * rows] or [0]
                    col_ws.append(max(max(labels), entry_w) if stacked else max(labels) + entry_w)
                width = sum(col_ws) + pad * (columns - 1)
                if width <= room_w and rows * field_h <= room_h:
                    return stacked, columns, rows, col_ws
                if width <= room_w:
                    fallback = (stacked, columns, rows, col_ws)
        return fallback or (True, 1, n, [max(max(label_ws), entry_w)])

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
        game, title, fields, buttons, entry_width = self._args
        fields = [Field(f.key, f.label, values.get(f.key, f.value), f.choices) for f in fields]
        return FormWindow(game, title, fields, buttons, entry_width=entry_width)
