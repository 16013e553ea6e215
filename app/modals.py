"""``ModalHost``: the game's questions and messages, one modal window at a time, and quitting.

Messages and questions queue; each opens when the one before is answered. Esc and the close
box give a question's last answer (Cancel). Quitting asks first when a training is unsaved.
"""

from __future__ import annotations

from typing import Callable

from app.dialogs import Choice, ChoiceDialog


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


class ModalHost:
    """The modal-window half of ``Game`` (it needs ``modal``, ``_modal_queue``, ``scenes``, ``runs_dir``)."""

    def show_message(self, text: str, title: str = "Problem", error: bool = True) -> None:
        """A message window (modal; Dismiss or Esc closes it)."""
        self._queue_modal(lambda: ChoiceDialog(self, text, [("Dismiss", None)], title))

    def confirm(
        self,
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

    def ask(self, text: str, choices: list[Choice], title: str = "Question", primary: int | None = 0) -> None:
        """A window with one button per (label, action); the last choice is what Esc and the close box answer."""
        self._queue_modal(lambda: ChoiceDialog(self, text, choices, title, primary=primary))

    def _queue_modal(self, make: Callable[[], ChoiceDialog]) -> None:
        self._modal_queue.append(make)
        self._show_next_modal()

    def _show_next_modal(self) -> None:
        if self.modal is None and self._modal_queue:
            self.modal = self._modal_queue.pop(0)()

    def _modal_done(self, action: Callable[[], None] | None) -> None:
        self.modal = None
        if action is not None:
            action()
        self._show_next_modal()

    def _rebuild_modal(self) -> None:
        """Lay the open modal out again (new window size or UI scale): same text, same choices."""
        modal = self.modal
        if modal is None:
            return
        text, title = modal.message, modal.window_display_title
        choices = [(b.text, modal.choices[b]) for b in modal.buttons]
        primary = next((i for i, b in enumerate(modal.buttons) if "#primary" in b.object_ids), None)
        modal.kill()
        self.modal = ChoiceDialog(self, text, choices, title, primary=primary)

    # ------------------------------------------------------------------ quitting
    def unsaved_scenes(self) -> list:
        """Open scenes holding work that is not on disk (a training never saved)."""
        scenes = [scene for scene in self.scenes if getattr(scene, "unsaved_work", lambda: None)()]
        kept = self.kept_training
        if (
            kept is not None
            and kept.unsaved()
            and not any(getattr(s, "controller", None) is kept for s in self.scenes)
        ):
            scenes.insert(0, KeptTraining(self, kept))
        return scenes

    def save_training(self, controller):
        """Write a ``TrainController``'s run to ``runs_dir``; None (and a message) when that fails."""
        from agents.errors import AgentError

        try:
            out = controller.save_run(self.runs_dir)
        except (OSError, AgentError) as exc:
            self.notify(f"cannot save the run: {exc}", seconds=8, error=True)
            return None
        self.notify(f"run saved to {out}")
        return out

    def request_quit(self) -> None:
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

    def quit_discarding_training(self) -> None:
        """Quit without saving: the training is dropped, so the next start does not offer to continue it."""
        self.discard_training = True
        if self.autosave is not None:
            try:
                self.autosave.drop_training()
            except OSError as exc:
                self.notify(f"cannot remove the training autosave: {exc.strerror or exc}", error=True)
        self.quit()
