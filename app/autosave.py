"""Autosave: the maze being edited and the training in progress, every minute and on exit.

``saves/autosave/maze.yaml`` is the editor's maze (``Maze.save``); ``saves/autosave/train/`` is
a run folder (``agents.runs.folder.write_run``) with ``checkpoint/`` (``agents.learning.checkpoint``), so a
restored training continues exactly where it stopped. Each file is written atomically, and
the training folder as a whole is swapped in by renames (written to ``train.partial/``, the
old one moved to ``train.old/``, then removed), so a crash mid-save never pairs one save's
``run.yaml`` with another's checkpoint. ``Autosaver`` only keeps the time and the folder;
each scene with an ``autosave(saver)`` method decides what it writes.
"""

from __future__ import annotations

import hashlib
import json
import re
import shutil
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from agents.errors import AgentError
from infra.fileio import atomic_write_text
from sim.maze import Maze, MazeError

#: Seconds between autosaves (tests shrink it, or drive ``Autosaver.clock``).
AUTOSAVE_INTERVAL_S = 60.0
MAZE_FILE = "maze.yaml"
TRAIN_DIR = "train"
#: Fingerprints of the autosaves the user declined to restore: not offered again until rewritten.
DECLINED_FILE = "declined.json"


class AutosaveError(Exception):
    """An autosave that cannot be restored (damaged, or from another version); one clear line."""


#: The ``train --resume`` command's advice in checkpoint errors: the app offers to discard the
#: autosave in its own dialog, so a teacher is never sent to find and delete a folder by hand.
_COMMAND_ADVICE = re.compile(
    r"\s*\(delete the checkpoint folder to train from scratch\)|;?\s*delete (it|the checkpoint folder) to train from scratch"
    r"|, or train from the start with python main\.py train --resume \S+ --restart"
)


def _app_words(text: str) -> str:
    """A checkpoint error as the app says it: without the command line's advice."""
    return _COMMAND_ADVICE.sub("", text).strip()


@dataclass
class RestoredTraining:
    """A training autosave read back: a trainer rebuilt and loaded from its checkpoint."""

    folder: Path
    maze: Maze
    config: object
    seed: int
    family_spec: str | None
    family: list[Maze] | None
    trainer: object
    train_seconds: float
    evaluation: list[dict] = field(default_factory=list)
    """The periodic greedy tests so far (``eval.csv``'s rows), shown again after the restore."""

    def describe(self) -> str:
        """One line for the restore dialog."""
        state = self.trainer.runs[0]
        where = f"the maze family {self.family_spec}" if self.family_spec else self.maze.name
        from app.ui.wording import run_title

        return (
            f"{run_title(self.config, short=True)} on {where}: {state.episode} of {self.config.episodes} episodes done, "
            f"ε {state.epsilon:.3f}, {state.env_steps} steps"
        )


class Autosaver:
    """When to autosave and where; ``clock`` is seconds (``time.monotonic`` unless a test fakes it)."""

    def __init__(
        self,
        folder: str | Path,
        interval: float = AUTOSAVE_INTERVAL_S,
        clock: Callable[[], float] = time.monotonic,
    ):
        self.folder = Path(folder)
        self.interval = float(interval)
        self.clock = clock
        self.last = clock()
        self.offered = False
        """True once the app has offered to restore this folder (once per start)."""
        self.saves = 0

    @property
    def maze_path(self) -> Path:
        """``maze.yaml``: the editor's maze."""
        return self.folder / MAZE_FILE

    @property
    def train_dir(self) -> Path:
        """``train/``: the training run folder with its checkpoint."""
        return self.folder / TRAIN_DIR

    def due(self) -> bool:
        """True when ``interval`` seconds have passed since the last autosave."""
        return self.clock() - self.last >= self.interval

    def mark(self) -> None:
        """Start the next interval now."""
        self.last = self.clock()
        self.saves += 1

    # ------------------------------------------------------------------ writing
    def save_maze(self, maze: Maze) -> Path:
        """Write the editor's maze (atomically, by ``Maze.save``)."""
        maze.save(self.maze_path)
        return self.maze_path

    def save_training(self, write: Callable[[Path], None]) -> Path:
        """``write(folder)`` fills a fresh folder, which then replaces ``train/`` by renames."""
        partial = self.folder / f"{TRAIN_DIR}.partial"
        old = self.folder / f"{TRAIN_DIR}.old"
        if partial.exists():
            shutil.rmtree(partial)  # a save that died half-way; ours, never the user's files
        partial.mkdir(parents=True)
        write(partial)
        if self.train_dir.exists():
            if old.exists():
                shutil.rmtree(old)
            self.train_dir.rename(old)
        partial.rename(self.train_dir)
        if old.exists():
            shutil.rmtree(old)
        return self.train_dir

    def drop_maze(self) -> None:
        """Remove the maze autosave (the maze is saved to a file, nothing to restore)."""
        self.maze_path.unlink(missing_ok=True)

    def drop_training(self) -> None:
        """Remove the training autosave ("Quit without saving": nothing to continue at the next start)."""
        for folder in (
            self.train_dir,
            self.folder / f"{TRAIN_DIR}.old",
            self.folder / f"{TRAIN_DIR}.partial",
        ):
            if folder.is_dir():
                shutil.rmtree(folder)

    # ------------------------------------------------------------------ declined offers
    def fingerprint(self, what: str) -> str | None:
        """A fingerprint of the ``'maze'`` or ``'train'`` autosave on disk (None when there is none)."""
        path = self.maze_path if what == "maze" else self.training_folder()
        if path is None:
            return None
        files = [path] if path.is_file() else sorted(p for p in path.rglob("*") if p.is_file())
        digest = hashlib.sha256()
        try:
            for file in files:
                digest.update(str(file.relative_to(self.folder)).encode())
                digest.update(file.read_bytes())
        except OSError:
            return None
        return digest.hexdigest()

    def _declined(self) -> dict:
        try:
            data = json.loads((self.folder / DECLINED_FILE).read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return {}
        return data if isinstance(data, dict) else {}

    def decline(self, what: str) -> None:
        """The user said no to restoring ``what`` (``'maze'`` or ``'train'``): do not ask again for it."""
        declined = self._declined()
        declined[what] = self.fingerprint(what)
        try:
            atomic_write_text(self.folder / DECLINED_FILE, json.dumps(declined))
        except OSError:
            pass  # then the question comes again at the next start; nothing is lost

    def was_declined(self, what: str) -> bool:
        """True when the ``what`` autosave on disk is the one the user declined before."""
        fingerprint = self.fingerprint(what)
        return fingerprint is not None and self._declined().get(what) == fingerprint

    # ------------------------------------------------------------------ reading
    def training_folder(self) -> Path | None:
        """The training autosave to offer (``train.old/`` when a save died between its renames)."""
        for folder in (self.train_dir, self.folder / f"{TRAIN_DIR}.old"):
            if folder.is_dir():
                return folder
        return None

    def has_maze(self) -> bool:
        """True when a maze autosave exists."""
        return self.maze_path.exists()

    def load_maze(self) -> Maze:
        """The autosaved maze; ``AutosaveError`` when it cannot be read."""
        try:
            return Maze.load(self.maze_path)
        except MazeError as exc:
            raise AutosaveError(str(exc)) from None

    def load_training(self) -> RestoredTraining:
        """Rebuild the autosaved trainer and load its checkpoint; ``AutosaveError`` when it cannot."""
        folder = self.training_folder()
        if folder is None:
            raise AutosaveError(f"{self.train_dir}: no training autosave")
        from agents.learning.checkpoint import load_checkpoint
        from agents.learning.trainer import Trainer
        from agents.runs.folder import read_run_family, read_run_started_from, read_run_yaml, run_fingerprint
        from sim.families import parse_family

        try:
            config, maze, seed = read_run_yaml(folder)
            spec = read_run_family(folder)
            family = parse_family(spec) if spec else None
            if family:
                trainer = Trainer([family[0]], [config], [seed], families=[family])
            else:
                trainer = Trainer.single(maze, config, seed)
            shapes = [tuple(p.shape) for p in trainer.learner.params]
            # the autosave records the run's fingerprint: a run.yaml edited since is refused
            load_checkpoint(
                trainer, folder / "checkpoint", [run_fingerprint(maze, config, seed, spec or None)]
            )
            # the saved run that this training continues, named again when it is saved
            trainer.runs[0].started_from = read_run_started_from(folder)
            if [tuple(p.shape) for p in trainer.learner.params] != shapes:
                # load_checkpoint takes the saved tensors as they are; a network of another size
                # would train on, silently unlike its run.yaml.
                raise AutosaveError(
                    f"{folder}: damaged; the checkpoint's network does not fit its run.yaml (hidden, observation)"
                )
        except AutosaveError:
            raise
        except (AgentError, MazeError) as exc:
            raise AutosaveError(_app_words(str(exc))) from None
        except (
            Exception
        ) as exc:  # torch and numpy raise many types for a checkpoint that does not fit the run
            raise AutosaveError(
                f"{folder}: damaged; the checkpoint does not fit its run.yaml ({type(exc).__name__}: {exc})"[
                    :400
                ]
            ) from None
        seconds = 0.0
        try:
            seconds = float(
                json.loads((folder / "train.json").read_text(encoding="utf-8")).get("wall_seconds", 0.0)
            )
        except (OSError, ValueError, TypeError, AttributeError):
            pass  # only the shown training time; not worth refusing the restore for
        from agents.learning.periodic_eval import read_eval_csv

        evaluation = read_eval_csv(folder)  # [] when unreadable: only the shown test history
        return RestoredTraining(folder, maze, config, seed, spec, family, trainer, seconds, evaluation)
