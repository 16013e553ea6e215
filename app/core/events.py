"""``EventRouter``: where each event of a frame goes (the event half of ``Game``).

In order: the window's own events (close, resize), the keys that work everywhere
(``GLOBAL_KEYS``), the F1 help while it is open, the UI manager, then the answers of the file
dialog, the open question and a form; input is kept from the scene while any of those is
open, and keys while a text entry has the focus. What is left goes to the scene. What
``EventRouter`` needs of the game is ``EventRouterNeeds``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Callable, Protocol

import pygame
import pygame_gui
from pygame_gui.elements import UIWindow
from pygame_gui.windows import UIFileDialog

from app.core.help import help_sections, turn_page
from app.core.keys import GLOBAL_KEYS
from app.core.overlays import Canvas
from app.ui.dialogs import ChoiceDialog

#: The input a modal window (message, question) or the file dialog keeps from the scene.
INPUT_EVENTS = (
    pygame.MOUSEBUTTONDOWN,
    pygame.MOUSEBUTTONUP,
    pygame.MOUSEMOTION,
    pygame.KEYDOWN,
    pygame.KEYUP,
    pygame.MOUSEWHEEL,
)
#: The input a form window (settings, Generate) keeps from the scene: all but mouse motion.
FORM_INPUT_EVENTS = tuple(t for t in INPUT_EVENTS if t != pygame.MOUSEMOTION)


class EventRouterNeeds(Protocol):
    """What ``EventRouter`` needs of the class it is mixed into (``Game``; the app's host test checks
    that a game has all of it and that the mixin uses nothing else)."""

    manager: pygame_gui.UIManager
    fullscreen: bool
    #: the open file dialog and what it calls with the path picked
    dialog: UIFileDialog | None
    _dialog_callback: Callable[[Path], None] | None
    #: the open message or question, a scene's extra windows (forms)
    modal: ChoiceDialog | None
    windows: list[UIWindow]
    #: the F1 help: open or not, and its page
    help_visible: bool
    help_page: int
    _pending: list[Callable[[], None]]
    #: Ctrl+S / F12 asked for a screenshot of this frame
    _shot_requested: bool

    @property
    def scene(self) -> Any: ...

    @property
    def canvas(self) -> Canvas: ...

    def typing(self) -> bool: ...

    def resized(self, size: tuple[int, int]) -> None: ...

    def close_dialog(self) -> None: ...

    def request_quit(self) -> None: ...

    def _modal_done(self, action: Callable[[], None] | None) -> None: ...

    def _press_form(self, window, button) -> None: ...


class EventRouter:
    """The events of ``Game``."""

    def handle_event(self: EventRouterNeeds, event: pygame.event.Event) -> None:
        """Global keys, then the UI manager, then the scene."""
        if self._window_event(event) or self._help_event(event):
            return
        consumed = self._process_ui(event)
        if self._dialog_answer(event) or self._modal_answer(event) or self._form_answer(event):
            return
        if self._kept_from_scene(event):
            return
        if self.scene is not None:
            self.scene.handle_event(event, consumed)

    def _window_event(self: EventRouterNeeds, event) -> bool:
        """Closing, resizing and the global keys; True when ``event`` was one."""
        if event.type == pygame.QUIT:
            self.request_quit()
            return True
        if event.type == pygame.VIDEORESIZE:
            if not self.fullscreen:
                self.resized(event.size)
            return True
        return event.type == pygame.KEYDOWN and GLOBAL_KEYS.run(self, event.key, event.mod)

    def _help_event(self: EventRouterNeeds, event) -> bool:
        """While the help is open a key turns its page or closes it, and so does a click."""
        if not (self.help_visible and event.type in (pygame.KEYDOWN, pygame.MOUSEBUTTONDOWN)):
            return False
        page = None
        if event.type == pygame.KEYDOWN:
            page = turn_page(self.canvas, help_sections(self.scene), self.help_page, event.key)
        if page is None:
            self.help_visible = False
        else:
            self.help_page = page
        return True

    def _process_ui(self: EventRouterNeeds, event) -> bool:
        """The UI manager's turn; True when a widget used ``event``."""
        try:
            return self.manager.process_events(event)
        except IndexError as exc:
            # pygame-gui 0.6.14's text entry raises "No selected rows." when it deletes a selection
            # that its text layout has lost (random key presses in the monkey test find it): that
            # key is dropped and the app goes on. Any other IndexError is a real fault.
            if str(exc) != "No selected rows.":
                raise
            return True

    def _dialog_answer(self: EventRouterNeeds, event) -> bool:
        """The file dialog picked a path or was closed."""
        if event.type == pygame_gui.UI_FILE_DIALOG_PATH_PICKED and event.ui_element is self.dialog:
            callback = self._dialog_callback
            self.dialog, self._dialog_callback = None, None
            if callback is not None:
                callback(Path(event.text))
            return True
        if event.type == pygame_gui.UI_WINDOW_CLOSE and event.ui_element is self.dialog:
            self.dialog, self._dialog_callback = None, None
            return True
        return False

    def _modal_answer(self: EventRouterNeeds, event) -> bool:
        """A button of the open question was pressed, or it was closed (its last answer)."""
        if self.modal is None:
            return False
        if event.type == pygame_gui.UI_BUTTON_PRESSED and event.ui_element in self.modal.choices:
            # kill() posts UI_WINDOW_CLOSE for this window; by then self.modal is the next one, so it is ignored.
            action = self.modal.choices[event.ui_element]
            self.modal.kill()
            self._modal_done(action)
            return True
        if event.type == pygame_gui.UI_WINDOW_CLOSE and event.ui_element is self.modal:
            self._modal_done(self.modal.cancel_action)  # Esc or the close box: the last choice
            return True
        return False

    def _form_answer(self: EventRouterNeeds, event) -> bool:
        """A form's button was pressed, or a form was closed."""
        if event.type == pygame_gui.UI_BUTTON_PRESSED:
            for window in list(self.windows):
                if event.ui_element in getattr(window, "actions", ()):
                    # The action runs after this frame's UI update: a question it asks is then made
                    # after the form is gone, or pygame-gui's window stack leaves it unclickable.
                    self._pending.append(lambda w=window, b=event.ui_element: self._press_form(w, b))
                    return True
        if event.type == pygame_gui.UI_WINDOW_CLOSE and event.ui_element in self.windows:
            self.windows.remove(event.ui_element)
            return True
        return False

    def _kept_from_scene(self: EventRouterNeeds, event) -> bool:
        """True when an open window keeps ``event`` from the scene, or a text entry has the keys."""
        if (self.modal is not None or self.dialog is not None) and event.type in INPUT_EVENTS:
            return True  # message, confirmation and file windows are modal
        if self.windows and event.type in FORM_INPUT_EVENTS:
            return True  # so are the settings and generate forms
        return event.type == pygame.KEYDOWN and self.typing()

    # ------------------------------------------------------------------ the global keys' actions
    def toggle_help(self: EventRouterNeeds) -> None:
        """F1: show the help from its first page, or hide it."""
        self.help_visible, self.help_page = not self.help_visible, 0

    def request_screenshot(self: EventRouterNeeds) -> None:
        """F12: a screenshot of the next frame, once it is drawn."""
        self._pending.append(self._screenshot_after_draw)

    def _screenshot_after_draw(self: EventRouterNeeds) -> None:
        self._shot_requested = True

    def escape(self: EventRouterNeeds) -> None:
        """Esc: close what is open, innermost first (dialog, question, form, help, text focus);
        with nothing open, the scene goes back."""
        if self.dialog is not None:
            self.close_dialog()
        elif self.modal is not None:
            self.modal.kill()  # posts UI_WINDOW_CLOSE: the "no" answer
        elif self.windows:
            self.windows.pop().kill()
        elif self.help_visible:
            self.help_visible = False
        elif self.typing():
            self.manager.set_focus_set(None)
        elif self.scene is not None:
            self.scene.back()
