"""Key maps: one table per screen of what each key does, what it is called and what F1 says.

A row of a key map is one entry of the F1 help: the keys as the help names them
("Ctrl+Z / Ctrl+Y"), the sentence, and the presses that run an action. The same table answers
the key handler (``KeyMap.run``), the help (``KeyMap.help_lines``), the buttons' tooltips
(``KeyMap.tooltip``) and a panel's short hints (``KeyMap.hints``), so a key cannot be bound in
one place and described differently in another.
"""

from __future__ import annotations

from dataclasses import dataclass

import pygame

#: Ctrl, or Cmd on a Mac: the app treats them alike.
CTRL_MODS = pygame.KMOD_CTRL | pygame.KMOD_META


@dataclass(frozen=True)
class Press:
    """One key press that runs ``action(*args)`` on the screen that owns the map.

    ``ctrl`` and ``shift`` say whether the modifier must be held (True), must not be (False)
    or does not matter (None). ``name`` is what a button's tooltip calls the key ("" when no
    button shows it); ``tip`` is that tooltip, with ``{key}`` standing for the name."""

    key: int
    action: str
    args: tuple = ()
    ctrl: bool | None = False
    shift: bool | None = None
    name: str = ""
    tip: str = "{key}"

    def matches(self, key: int, mod: int) -> bool:
        """True when ``key`` with the modifiers ``mod`` is this press."""
        if key != self.key:
            return False
        if self.ctrl is not None and self.ctrl != bool(mod & CTRL_MODS):
            return False
        return self.shift is None or self.shift == bool(mod & pygame.KMOD_SHIFT)


@dataclass(frozen=True)
class KeyRow:
    """One entry of the help: ``keys`` as shown, the ``help`` sentence, the presses it covers
    (none for mouse gestures) and an optional short ``hint`` for a side panel (``{keys}``
    stands for the row's keys)."""

    keys: str
    help: str
    presses: tuple[Press, ...] = ()
    hint: str | None = None


class KeyMap:
    """The rows of one screen's keys, in the order the help lists them."""

    def __init__(self, rows: tuple[KeyRow, ...] | list[KeyRow]):
        self.rows = tuple(rows)

    def press_for(self, key: int, mod: int = 0) -> Press | None:
        """The press ``key`` with ``mod`` is, or None when the map has none."""
        for row in self.rows:
            for press in row.presses:
                if press.matches(key, mod):
                    return press
        return None

    def run(self, target, key: int, mod: int = 0) -> bool:
        """Run the action of ``key`` on ``target`` (the screen's object); False when unbound."""
        press = self.press_for(key, mod)
        if press is None:
            return False
        getattr(target, press.action)(*press.args)
        return True

    def help_lines(self) -> list[tuple[str, str]]:
        """(keys, sentence) per row, for the F1 help."""
        return [(row.keys, row.help) for row in self.rows]

    def key_name(self, action: str, *args) -> str:
        """What the first named press of ``action(*args)`` is called ("" when none is named)."""
        for row in self.rows:
            for press in row.presses:
                if press.action == action and press.args == args and press.name:
                    return press.name
        return ""

    def tooltip(self, action: str, *args) -> str | None:
        """The tooltip of the button that does ``action(*args)``: its key, and the press's tip."""
        for row in self.rows:
            for press in row.presses:
                if press.action == action and press.args == args and press.name:
                    return press.tip.format(key=press.name)
        return None

    def hints(self) -> list[str]:
        """The short hints of the rows that have one, in order."""
        return [row.hint.format(keys=row.keys) for row in self.rows if row.hint]


#: The keys that work on every screen (the game handles them before the scene sees them).
GLOBAL_KEYS = KeyMap(
    (
        KeyRow("F1", "Shows or hides this help.", (Press(pygame.K_F1, "toggle_help", ctrl=None),)),
        KeyRow(
            "Esc",
            "Goes back to the previous screen; an open window or dialog is closed first.",
            (Press(pygame.K_ESCAPE, "escape", ctrl=None),),
        ),
        KeyRow(
            "F2",
            "Makes text and buttons bigger (1x, 1.5x, 2x) so a projected screen can be read at the back.",
            (Press(pygame.K_F2, "cycle_ui_scale", ctrl=None),),
        ),
        KeyRow(
            "F11", "Switches full screen on or off.", (Press(pygame.K_F11, "toggle_fullscreen", ctrl=None),)
        ),
        KeyRow(
            "F12",
            "Saves a picture of the window in saves/screenshots/.",
            (Press(pygame.K_F12, "request_screenshot", ctrl=None),),
        ),
    )
)
