"""The editor's maze files: nothing unsaved is dropped without a question, shipped mazes stay as shipped.

``EditorFiles`` is a mixin of ``EditorScene`` (what it needs of the scene is ``EditorFilesHost``). Open… over unsaved edits asks Save / Discard /
Cancel, as Restart and Quit do in the train view. The paper's mazes under
``saves/mazes/paper/`` ship with the program and are read-only to Save: saving onto one offers
Save as… a new file in the user's mazes folder instead. A maze that is on disk as it is on
screen needs no autosave, so saving it also removes a maze autosave (no restore question for it
at the next start).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Callable, Protocol

from app import data_root
from app.scenes.editor.model import EditorModel
from sim.constants import Cell
from sim.maze import Maze, MazeError

if TYPE_CHECKING:  # the game is handed to a scene; a scene never imports it
    from app.core.game import Game


def shipped_dir() -> Path:
    """``saves/mazes/paper``: the mazes the program ships with (read-only to Save)."""
    return data_root() / "saves" / "mazes" / "paper"


def is_shipped(path: str | Path) -> bool:
    """True when ``path`` is inside ``shipped_dir()``."""
    try:
        Path(path).resolve().relative_to(shipped_dir().resolve())
    except ValueError:
        return False
    return True


class EditorFilesHost(Protocol):
    """What ``EditorFiles`` needs of the scene it is mixed into (``EditorScene``; the app's host
    test checks that the scene has all of it and that the mixin uses nothing else)."""

    game: Game
    model: EditorModel
    path: Path | None
    selected: Cell | None
    status_problem: str | None
    #: the maze the last autosave wrote (the scene sets it when it opens)
    _autosaved: Maze | None

    def _revalidate(self) -> None: ...


class EditorFiles:
    """Open… / Save… of ``EditorScene``."""

    #: The editor's state when it last matched a file (opened, saved, or a fresh blank grid);
    #: ``None`` when the maze on screen was never on disk (a generated or restored maze).
    _saved_snapshot = None

    def mark_saved(self: EditorFilesHost) -> None:
        """The maze on screen is now on disk as it is (or is a fresh blank grid)."""
        self._saved_snapshot = self.model.snapshot()

    def has_unsaved_edits(self: EditorFilesHost) -> bool:
        """True when the maze on screen differs from the file it came from (or was never saved)."""
        return self.model.snapshot() != self._saved_snapshot

    # ------------------------------------------------------------------ open
    def open_dialog(self: EditorFilesHost) -> None:
        """Open…: pick a maze file; over unsaved edits, ask Save / Discard / Cancel first."""
        if not self.has_unsaved_edits():
            self._open_file_dialog()
            return
        where = f" since it was opened from {self.path.name}" if self.path else ""
        self.game.ask(
            f"The maze {self.model.name} has changes that are not saved{where}. "
            "Opening another maze replaces it: save it first, or discard the changes?",
            [
                ("Save…", lambda: self.save_dialog(then=self._open_file_dialog)),
                ("Discard changes", self._open_file_dialog),
                ("Cancel", None),
            ],
            title="Unsaved maze",
        )

    def _open_file_dialog(self: EditorFilesHost) -> None:
        initial = self.path if (self.path and self.path.exists()) else self.game.mazes_dir
        self.game.open_file_dialog(
            "Open a maze (.yaml)", self.open_path, initial=initial, suffixes={".yaml", ".yml"}
        )

    def open_path(self: EditorFilesHost, path: Path) -> None:
        """Load ``path`` into the editor (undoable); errors are shown, not raised."""
        try:
            maze = Maze.load(path)
        except MazeError as exc:
            self.game.notify(str(exc), seconds=10, error=True)
            return
        self.model.load(maze)
        self.path = Path(path)
        self.selected = None
        self._revalidate()
        self.mark_saved()
        shipped = " (a shipped maze: Save… writes a copy)" if is_shipped(path) else ""
        self.game.notify(f"opened {path}{shipped}")

    # ------------------------------------------------------------------ save
    def save_dialog(self: EditorFilesHost, then: Callable[[], None] | None = None) -> None:
        """Save…: choose where to write the maze; ``then()`` runs after a successful save."""
        if self.status_problem:
            self.game.notify(f"cannot save an invalid maze: {self.status_problem}", seconds=8, error=True)
            return
        self._save_as_dialog(then, initial=self.path if self.path and not is_shipped(self.path) else None)

    def _save_as_dialog(
        self: EditorFilesHost, then: Callable[[], None] | None, initial: Path | None = None
    ) -> None:
        if initial is None:
            initial = self.game.mazes_dir / f"{self.model.name}.yaml"
        self.game.open_file_dialog(
            "Save the maze as (.yaml)",
            lambda path: self.save_path(path, then),
            initial=initial,
            existing_only=False,
        )

    def save_path(self: EditorFilesHost, path: Path, then: Callable[[], None] | None = None) -> None:
        """Write the maze to ``path`` (``.yaml`` added when missing); a shipped maze is never overwritten."""
        path = Path(path)
        if path.suffix.lower() not in (".yaml", ".yml"):
            path = path.with_name(path.name + ".yaml")
        problem = self.model.problem()
        if problem:
            self.game.notify(f"cannot save an invalid maze: {problem}", seconds=8, error=True)
            return
        if is_shipped(path):
            self.game.ask(
                f"{path.name} is one of the paper's mazes that ship with the program; it is read-only, "
                "so the original stays as it is. Save your maze as a new file instead?",
                [("Save as…", lambda: self._save_as_dialog(then)), ("Cancel", None)],
                title="A shipped maze",
            )
            return
        self.model.name = path.stem
        try:
            self.model.to_maze().save(path)
        except OSError as exc:
            self.game.notify(f"cannot write {path}: {exc.strerror or exc}", seconds=8, error=True)
            return
        self.path = path
        self.mark_saved()
        self._drop_maze_autosave()
        self.game.notify(f"saved {path}")
        if then is not None:
            then()

    # ------------------------------------------------------------------ autosave
    def autosave(self: EditorFilesHost, saver) -> Path | None:
        """Write the maze to ``saver``'s folder if it has unsaved edits and changed since the last autosave.

        An invalid maze (say, a walled-in goal half-way through an edit) could not be loaded
        back, so it keeps the last valid autosave.
        """
        if self.model.problem() or not self.has_unsaved_edits():
            return None
        maze = self.model.to_maze()
        if maze == self._autosaved:
            return None
        path = saver.save_maze(maze)
        self._autosaved = maze
        self.owns_autosave = True
        return path

    #: True when the maze autosave on disk is this editor's (written by it, or restored from it).
    owns_autosave = False

    def _drop_maze_autosave(self: EditorFilesHost) -> None:
        """The maze is on disk now: its autosave would only ask a needless question at the next start."""
        saver = self.game.autosave
        if saver is not None and self.owns_autosave:
            saver.drop_maze()
            self.owns_autosave = False
        self._autosaved = self.model.to_maze()
