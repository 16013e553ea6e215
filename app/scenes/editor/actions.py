"""What the editor's buttons and keys do besides painting: undo, validate, generate, train, test a run,
run the pre-trained seeing agent (``EditorActions``, a mixin of ``EditorScene``; what it needs of
the scene is ``EditorActionsHost``)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Protocol

from agents.errors import AgentError
from agents.learning.presets import app_default
from agents.runs import shipped
from app import project_root
from app.core.overlays import draw_busy
from app.scenes.editor.model import EditorModel
from app.ui.dialogs import app_wording
from app.ui.forms import Field, FormWindow
from app.ui.wording import SEEING_FAILED, SEEING_LOADING, seeing_missing
from sim.constants import Cell
from sim.generate import DEFAULT_DENSITY, generate_maze
from sim.maze import MazeError

if TYPE_CHECKING:  # the game is handed to a scene; a scene never imports it
    from app.core.game import Game

GENERATE_FIELDS = (
    ("rows", "Rows", "12"),
    ("cols", "Cols", "12"),
    ("density", "Density", f"{DEFAULT_DENSITY:g}"),
    ("obstacles", "Obstacles", "1"),
    ("seed", "Seed", "0"),
)


def seeing_agent_dir() -> Path:
    """The shipped seeing agent's run folder, looked up when asked (tests point it elsewhere)."""
    return shipped.SEEING_AGENT


def _shown_path(folder: Path) -> str:
    """``folder`` as the project names it (``saves/agents/...``) when it is inside the project."""
    try:
        return Path(folder).resolve().relative_to(project_root()).as_posix()
    except ValueError:
        return str(folder)


class EditorActionsHost(Protocol):
    """What ``EditorActions`` needs of the scene it is mixed into (``EditorScene``; the app's
    host test checks that the scene has all of it and that the mixin uses nothing else)."""

    game: Game
    model: EditorModel
    path: Path | None
    selected: Cell | None
    form_values: dict[str, str]
    status_problem: str | None
    status_path: list[Cell] | None
    show_path: bool

    def _revalidate(self) -> None: ...

    def _changed(self) -> None: ...


class EditorActions:
    """Undo / redo, Validate, the Generate window, Train, Test run… and the seeing agent."""

    def undo(self: EditorActionsHost) -> None:
        """Ctrl+Z."""
        if self.model.undo():
            self._after_restore()
        else:
            self.game.notify("nothing to undo")

    def redo(self: EditorActionsHost) -> None:
        """Ctrl+Y."""
        if self.model.redo():
            self._after_restore()
        else:
            self.game.notify("nothing to redo")

    def _after_restore(self: EditorActionsHost) -> None:
        if self.selected not in self.model.obstacles:
            self.selected = None
        self._revalidate()

    def validate(self: EditorActionsHost) -> None:
        """Check the maze: draw its A* path, or say why there is none."""
        self._revalidate()
        self.show_path = True
        if self.status_problem:
            self.game.notify(f"invalid: {self.status_problem}", seconds=8, error=True)
        else:
            self.game.notify(f"valid: the shortest path has {len(self.status_path) - 1} steps")

    def toggle_path(self: EditorActionsHost) -> None:
        """A: show or hide the shortest path."""
        self.show_path = not self.show_path

    def clear_waypoints(self: EditorActionsHost) -> None:
        """C: the selected obstacle's waypoints go (one undo step); nothing without a selection."""
        if self.selected is None:
            return
        self.model.begin()
        self.model.clear_waypoints(self.selected)
        self.model.end()
        self._changed()

    # ------------------------------------------------------------------ generate
    def open_generate(self: EditorActionsHost) -> None:
        """The Generate window: rows, cols, density, obstacles, seed; Generate or a blank grid."""
        if self.model.seed is not None:
            self.form_values["seed"] = str(
                self.model.seed
            )  # the seed of the maze on screen (its name ends -s<seed>)
        fields = [Field(key, label, self.form_values[key]) for key, label, _ in GENERATE_FIELDS]
        self.game.open_window(
            FormWindow(
                self.game,
                "Generate a maze",
                fields,
                [
                    ("Generate", self.generate_from),
                    ("Blank grid", self.blank_from),
                    ("Cancel", lambda v: None),
                ],
                entry_width=110,
            )
        )

    def generate_from(self: EditorActionsHost, values: dict[str, str]):
        """Generate with the form's ``values``; a bad value keeps the window open."""
        self.form_values.update({k: v.strip() for k, v in values.items()})
        return None if self.generate() else False

    def blank_from(self: EditorActionsHost, values: dict[str, str]):
        """A blank grid of the form's rows and cols; a bad value keeps the window open."""
        self.form_values.update({k: v.strip() for k, v in values.items()})
        return None if self.blank_from_form() else False

    def _read_form(self: EditorActionsHost) -> dict:
        values = self.form_values
        try:
            out = {
                "rows": int(values["rows"]),
                "cols": int(values["cols"]),
                "density": float(values["density"]),
                "obstacles": int(values["obstacles"]),
                "seed": int(values["seed"]),
            }
        except ValueError:
            raise MazeError(
                "the generate fields need whole numbers (rows, cols, obstacles, seed) and a density like 0.25"
            ) from None
        return out

    def generate(self: EditorActionsHost) -> bool:
        """Generate a random solvable maze from the form's settings (undoable); False when they are bad."""
        try:
            form = self._read_form()
            maze = generate_maze(
                form["rows"],
                form["cols"],
                density=form["density"],
                n_dynamic=form["obstacles"],
                seed=form["seed"],
            )
        except (MazeError, ValueError) as exc:
            self.game.notify(f"cannot generate: {exc}", seconds=8, error=True)
            return False
        self.model.load(maze)
        self.selected = None
        self.path = None
        self._revalidate()
        self.game.notify(f"generated {maze.name}")
        return True

    def blank_from_form(self: EditorActionsHost) -> bool:
        """An empty grid of the form's rows and cols (undoable); False when they are bad."""
        try:
            form = self._read_form()
            self.model.blank(form["rows"], form["cols"])
        except MazeError as exc:
            self.game.notify(f"cannot make a blank maze: {exc}", seconds=8, error=True)
            return False
        self.selected = None
        self.path = None
        self._revalidate()
        return True

    # ------------------------------------------------------------------ leaving for another scene
    def train(self: EditorActionsHost, after: Path | None = None) -> None:
        """Open the train scene on this maze (``after``: starting from that saved run); an invalid
        maze is refused with the reason."""
        problem = self.model.problem()
        if problem:
            self.game.notify(f"cannot train: {problem}", seconds=10, error=True)
            return
        g, maze = self.game, self.model.to_maze()
        kept = g.kept_training  # the training left with Back, if any
        same = kept is not None and not kept.family and kept.base_maze == maze and after is None

        def start_new() -> None:
            if after is not None:
                self._train_after(maze, after)
                return
            g.kept_training = None
            g.open_scene("train", maze=maze)

        def save_then_new() -> None:
            if g.save_training(kept) is not None:
                start_new()

        if kept is None or (not same and not kept.unsaved()):
            start_new()
            return
        choices = [("Continue it", lambda: g.open_scene("train", controller=kept))] if same else []
        if kept.unsaved():
            choices += [("Save it, start new", save_then_new), ("Discard it, start new", start_new)]
        else:
            choices += [("Start a new run", start_new)]
        where = "on this maze" if same else "on another maze"
        saved = "It is not saved." if kept.unsaved() else "It is saved."
        g.ask(
            f"There is a training {where}: {kept.describe()}. {saved}",
            choices + [("Cancel", None)],
            title="Train again",
        )

    def _pick_run(self: EditorActionsHost, title: str, refusal: str, then) -> None:
        """The file dialog for a run folder (a file picked in it stands for its folder), on a
        valid maze only: ``then(folder)``; else ``refusal`` with the maze's problem."""
        if self.status_problem:
            self.game.notify(f"{refusal}: {self.status_problem}", seconds=8, error=True)
            return
        runs = self.game.runs_dir
        self.game.open_file_dialog(
            title,
            lambda path: then(path.parent if path.is_file() else path),
            initial=runs if runs.is_dir() else None,
            directories=True,
        )

    def train_after_dialog(self: EditorActionsHost) -> None:
        """Pick a saved run folder to train this maze after it (the paper's maze-after-maze training)."""
        self._pick_run(
            "Train this maze after a saved run: pick its folder",
            "cannot train",
            lambda folder: self.train(after=folder),
        )

    def _train_after(self: EditorActionsHost, maze, folder: Path) -> None:
        """The train view on ``maze``, its agent starting from the run in ``folder``; a run it
        cannot start from is a message, and the editor stays."""
        from app.scenes.train.controller import TrainController  # torch: when a training starts

        g = self.game
        try:
            controller = TrainController.after(maze, Path(folder), episodes=app_default("ddqna").episodes)
        except (AgentError, MazeError) as exc:
            g.show_message(app_wording(str(exc)), title="Cannot train after this run")
            return
        g.kept_training = None
        g.open_scene("train", controller=controller)

    def seeing_agent(self: EditorActionsHost) -> None:
        """The train view running the pre-trained seeing agent on this maze, without training it;
        an invalid maze is refused as Test run… refuses it, and a seeing agent that is not
        installed (or cannot be read) is a message: the editor stays. A training kept from an
        earlier visit stays kept (nothing here replaces it)."""
        from app.scenes.train.controller import TrainController  # torch: when a training starts

        g = self.game
        problem = self.model.problem()
        if problem:
            g.notify(f"cannot run the seeing agent on an invalid maze: {problem}", seconds=8, error=True)
            return
        folder = seeing_agent_dir()
        if not (folder / "run.yaml").is_file():
            g.show_message(seeing_missing(_shown_path(folder)), title=SEEING_FAILED)
            return
        if g.screen is not None:  # torch and the network load in seconds the first time
            draw_busy(g.canvas, SEEING_LOADING)
        try:
            controller = TrainController.watch(self.model.to_maze(), folder)
        except (AgentError, MazeError) as exc:
            g.show_message(app_wording(str(exc)), title=SEEING_FAILED)
            return
        g.open_scene("train", controller=controller)

    def test_run_dialog(self: EditorActionsHost) -> None:
        """Pick a run folder to test on this maze."""
        self._pick_run(
            "Test a run on this maze: pick its folder", "cannot test on an invalid maze", self.test_run_path
        )

    def test_run_path(self: EditorActionsHost, path: Path) -> None:
        """Open the run folder ``path`` in the replay scene, testing on this maze; problems get a dialog."""
        path = Path(path)
        if path.is_file():
            path = path.parent
        problem = self.model.problem()
        if problem:
            self.game.notify(f"cannot test on an invalid maze: {problem}", seconds=8, error=True)
            return
        self.game.try_open_scene(
            "replay", "Cannot test this run here", run_dir=path, maze=self.model.to_maze()
        )
