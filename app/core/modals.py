"""``ModalHost``: the game's questions and messages, one modal window at a time, its file
dialog and a scene's extra windows (forms), and quitting.

Messages and questions queue; each opens when the one before is answered. Esc and the close
box give a question's last answer (Cancel). Quitting asks first when a training is unsaved.
What ``ModalHost`` needs of the game is ``ModalHostNeeds``.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Callable, Protocol

import pygame
import pygame_gui
from pygame_gui.elements import UIWindow
from pygame_gui.windows import UIFileDialog

from agents.errors import AgentError
from app import data_root
from app.autosave import Autosaver
from app.ui.dialogs import Choice, ChoiceDialog, fit_file_dialog


class KeptTraining:
    """A training kept after its scene closed, as ``request_quit`` asks about it."""

    def __init__(self, game, controller):
        self.game, self.controller = game, controller

    def unsaved_work(self) -> str:
        """The sentence the quit question starts with."""
        return f"The training ({self.controller.describe()}) is not saved."

    def save_run(self):
        """Write it to the game's runs folder; None (and a message) when that fails."""
        return self.game.save_training(self.controller)


class ModalHostNeeds(Protocol):
    """What ``ModalHost`` needs of the class it is mixed into (``Game``; the app's host test checks
    that a game has all of it and that the mixin uses nothing else)."""

    manager: pygame_gui.UIManager
    #: the open message or question, the ones waiting behind it
    modal: ChoiceDialog | None
    _modal_queue: list[Callable[[], ChoiceDialog]]
    #: the open file dialog and what it calls with the path picked
    dialog: UIFileDialog | None
    _dialog_callback: Callable[[Path], None] | None
    #: a scene's extra windows (forms)
    windows: list[UIWindow]
    scenes: list
    mazes_dir: Path
    runs_dir: Path
    autosave: Autosaver | None
    #: a training kept after its scene closed (a train controller), and "Quit without saving"
    kept_training: Any
    discard_training: bool

    @property
    def size(self) -> tuple[int, int]: ...

    @property
    def content_bottom(self) -> int: ...

    def px(self, value: float) -> int: ...

    def notify(self, text: str, seconds: float = 5.0, error: bool = False) -> None: ...

    def remember(self, **changes) -> None: ...

    def quit(self) -> None: ...


class ModalHost:
    """The modal-window half of ``Game``."""

    def show_message(self: ModalHostNeeds, text: str, title: str = "Problem", error: bool = True) -> None:
        """A message window (modal; Dismiss or Esc closes it)."""
        self._queue_modal(lambda: ChoiceDialog(self, text, [("Dismiss", None)], title))

    def confirm(
        self: ModalHostNeeds,
        text: str,
        on_yes: Callable[[], None],
        on_no: Callable[[], None] | None = None,
        *,
        title: str = "Confirm",
        action: str = "OK",
    ) -> None:
        """A yes / no window (modal): ``on_yes()`` for the action button, ``on_no()`` for Cancel, the close box or Esc."""
        self._queue_modal(
            lambda: ChoiceDialog(self, text, [(action, on_yes), ("Cancel", on_no)], title, primary=0)
        )

    def ask(
        self: ModalHostNeeds,
        text: str,
        choices: list[Choice],
        title: str = "Question",
        primary: int | None = 0,
    ) -> None:
        """A window with one button per (label, action); the last choice is what Esc and the close box answer."""
        self._queue_modal(lambda: ChoiceDialog(self, text, choices, title, primary=primary))

    def _queue_modal(self: ModalHostNeeds, make: Callable[[], ChoiceDialog]) -> None:
        self._modal_queue.append(make)
        self._show_next_modal()

    def _show_next_modal(self: ModalHostNeeds) -> None:
        if self.modal is None and self._modal_queue:
            self.modal = self._modal_queue.pop(0)()

    def _modal_done(self: ModalHostNeeds, action: Callable[[], None] | None) -> None:
        self.modal = None
        if action is not None:
            action()
        self._show_next_modal()

    def _rebuild_modal(self: ModalHostNeeds) -> None:
        """Lay the open modal out again (new window size or UI scale): same text, same choices."""
        modal = self.modal
        if modal is None:
            return
        text, title = modal.message, modal.window_display_title
        choices = [(b.text, modal.choices[b]) for b in modal.buttons]
        primary = next((i for i, b in enumerate(modal.buttons) if "#primary" in b.object_ids), None)
        modal.kill()
        self.modal = ChoiceDialog(self, text, choices, title, primary=primary)

    # ------------------------------------------------------------------ extra windows
    def open_window(self: ModalHostNeeds, window: UIWindow) -> UIWindow:
        """Track a scene's extra window (closed with Esc, on a resize and on a scene change)."""
        self.close_windows()
        self.windows.append(window)
        return window

    def _press_form(self: ModalHostNeeds, window, button) -> None:
        if window not in self.windows:
            return
        values = window.values()
        self.windows.remove(window)
        window.kill()
        if window.actions[button](values) is False:  # a bad value: the form opens again as it was
            self.open_window(window.reopen(values))

    def close_windows(self: ModalHostNeeds) -> None:
        """Close the scene's extra windows (settings, forms)."""
        for window in self.windows:
            window.kill()
        self.windows.clear()

    # ------------------------------------------------------------------ the file dialog
    def open_file_dialog(
        self: ModalHostNeeds,
        title: str,
        callback: Callable[[Path], None],
        *,
        initial: str | os.PathLike | None = None,
        directories: bool = False,
        existing_only: bool = True,
        suffixes: set[str] | None = None,
    ) -> UIFileDialog:
        """pygame-gui's file dialog; ``callback(path)`` when the user picks a path (a file's folder is
        remembered as ``mazes_dir``, the last folder used)."""
        self.close_dialog()
        w, h = self.size[0], self.content_bottom
        rect = pygame.Rect(
            0,
            0,
            min(w - self.px(20), max(int(w * 0.6), self.px(760))),
            min(h - self.px(20), max(int(h * 0.7), self.px(520))),
        )
        rect.center = (w // 2, h // 2)
        if directories:
            suffixes = {"/"}  # no file name ends in "/": a folder picker lists folders only
        # pygame-gui adds its title bar to the height asked for: ask for the rest
        title_bar = self.manager.get_theme().get_misc_data("title_bar_height", ["window"]) or "28"
        rect = pygame.Rect(rect.x, rect.y + int(title_bar) // 2, rect.width, rect.height - int(title_bar))
        self.dialog = UIFileDialog(
            rect,
            self.manager,
            window_title=title,
            initial_file_path=str(initial) if initial else None,
            allow_existing_files_only=existing_only,
            allow_picking_directories=directories,
            allowed_suffixes=suffixes,
            always_on_top=True,
        )
        # The dialog's delete button would let a stray click remove a file; this app never deletes.
        delete = self.dialog.delete_button
        delete.disable()
        delete.enable = lambda: None
        delete.hide()
        fit_file_dialog(self.dialog, self)
        if not directories:  # a maze file: its folder is where the next dialog starts, at every start
            picked = callback

            def callback(path: Path) -> None:
                if _keeps_folder(Path(path).parent):
                    self.mazes_dir = Path(path).parent
                    self.remember(last_folder=self.mazes_dir.resolve())
                picked(path)

        self._dialog_callback = callback
        return self.dialog

    def close_dialog(self: ModalHostNeeds) -> None:
        """Close the open file dialog and the scene's extra windows, if any."""
        self.close_windows()
        if self.dialog is not None:
            self.dialog.kill()
        self.dialog = None
        self._dialog_callback = None

    # ------------------------------------------------------------------ quitting
    def unsaved_scenes(self: ModalHostNeeds) -> list:
        """Open scenes holding work that is not on disk (a training never saved)."""
        scenes = [scene for scene in self.scenes if _holds_unsaved_work(scene)]
        kept = self.kept_training
        if (
            kept is not None
            and kept.worth_saving()
            and not any(getattr(s, "controller", None) is kept for s in self.scenes)
        ):
            scenes.insert(0, KeptTraining(self, kept))
        return scenes

    def save_training(self: ModalHostNeeds, controller):
        """Write a ``TrainController``'s run to ``runs_dir``; None (and a message) when that fails."""
        try:
            out = controller.save_run(self.runs_dir)
        except (OSError, AgentError) as exc:
            self.notify(f"cannot save the run: {exc}", seconds=8, error=True)
            return None
        self.notify(f"run saved to {out}")
        return out

    def request_quit(self: ModalHostNeeds) -> None:
        """Quit, but first ask about an unsaved training (Save / Discard / Cancel)."""
        unsaved = self.unsaved_scenes()
        if not unsaved:
            self.quit()
            return
        scene = unsaved[-1]

        def save_then_quit() -> None:
            if scene.save_run() is not None:
                self.quit()

        # The training waits behind this window (the train scene does not step while a window is
        # open), so the episode count in the question is the one that is saved.
        self.ask(
            f"{scene.unsaved_work()} Save it as a run before quitting?",
            [
                ("Save and quit", save_then_quit),
                ("Quit without saving", self.quit_discarding_training),
                ("Cancel", None),
            ],
            title="Unsaved training",
        )

    def quit_discarding_training(self: ModalHostNeeds) -> None:
        """Quit without saving: the training is dropped, so the next start does not offer to continue it."""
        self.discard_training = True
        if self.autosave is not None:
            try:
                self.autosave.drop_training()
            except OSError as exc:
                self.notify(f"cannot remove the training autosave: {exc.strerror or exc}", error=True)
        self.quit()


def _keeps_folder(folder: Path) -> bool:
    """True for a folder the next file dialog may start in: any but the shipped mazes' folder
    (``saves/mazes/paper``, read-only to Save: a Save as… must not propose it)."""
    shipped = (data_root() / "saves" / "mazes" / "paper").resolve()
    folder = Path(folder).resolve()
    return folder != shipped and shipped not in folder.parents


def _holds_unsaved_work(scene) -> bool:
    """True when quitting would lose ``scene``'s work; a training of 0 episodes is no such work."""
    controller = getattr(scene, "controller", None)
    if controller is not None and not controller.worth_saving():
        return False
    return bool(getattr(scene, "unsaved_work", lambda: None)())
