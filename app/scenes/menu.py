"""``MenuScene``: the first screen. New, blank or saved mazes, the paper's environments, runs, settings.

When the app starts with autosaves in ``saves/autosave/`` the menu offers to restore the maze
into the editor and to continue the training in the train scene (one dialog for both, or one
for the one there is); declining leaves the files (the next autosave overwrites them) but the
same autosave is not offered again.
A damaged autosave is reported, not raised.
"""

from __future__ import annotations

import time
from pathlib import Path

import pygame
import pygame_gui

from app import data_root, project_root
from app.autosave import AutosaveError
from app.scenes.base import Scene
from app.ui.forms import WideDropDown
from app.ui.text import wrap_text
from app.ui.theme import ACCENT, SIZE_BODY, SIZE_TITLE, TEXT, TEXT_DIM
from sim.generate import generate_maze
from sim.maze import Maze, MazeError

SCALE_LABELS = {1.0: "UI scale 1x", 1.5: "UI scale 1.5x", 2.0: "UI scale 2x"}
SUBTITLE = "Build mazes with moving obstacles and watch Double DQN, guided by A*, learn to cross them"
FOOTER = "F1 help  ·  F2 UI scale  ·  F11 full screen  ·  F12 screenshot  ·  Esc back"


def _saved_when(path: Path) -> str:
    """'autosaved 2024-05-01 14:03' from the file's time."""
    try:
        return "autosaved " + time.strftime("%Y-%m-%d %H:%M", time.localtime(path.stat().st_mtime))
    except OSError:
        return "autosaved"


def paper_dir() -> Path:
    """``saves/mazes/paper``."""
    return data_root() / "saves" / "mazes" / "paper"


def paper_mazes() -> list[str]:
    """Names of the paper's environments (env-01 … env-11-k3)."""
    return sorted(p.stem for p in paper_dir().glob("*.yaml"))


class MenuScene(Scene):
    """The main menu."""

    name = "menu"
    title = "menu"

    def __init__(self, game):
        super().__init__(game)
        names = paper_mazes()
        self.paper_choice = "env-01" if "env-01" in names else (names[0] if names else "")

    def enter(self) -> None:
        """Build the widgets; the first time in an app with autosave, offer to restore."""
        super().enter()
        self.offer_restore()

    def build(self) -> None:
        """Title, subtitle and one column of buttons (two when the window is too low for one), all measured."""
        g = self.game
        w = g.size[0]
        pad, gap = g.px(16), g.px(10)
        bh = max(self.button_height, g.px(40))
        body = g.px(SIZE_BODY)
        line = g.text.font(body).get_linesize()
        self.title_h = g.text.font(g.px(SIZE_TITLE), True).get_linesize()
        self.subtitle = wrap_text(g.text, SUBTITLE, body, w - 2 * pad)
        self.footer = wrap_text(g.text, FOOTER, body, w - 2 * pad)
        names = paper_mazes()
        rows = [
            ("New random maze", self.new_random, "a random solvable 12 x 12 maze with one obstacle", True),
            ("Blank maze", self.new_blank, "an empty 12 x 12 grid", False),
            ("Open maze…", self.open_maze, "a .yaml maze file", False),
        ]
        rows += [("paper", None, None, False)] if names else []
        rows += [
            ("Open run…", self.open_run, "a run folder under saves/runs", False),
            ("scale", None, None, False),
            ("Quit", g.request_quit, None, False),
        ]
        heights = [(bh + line if name == "paper" else bh) + gap for name, *_ in rows]
        top = pad + self.title_h + len(self.subtitle) * line + gap
        room = g.content_bottom - top - len(self.footer) * line - pad
        for columns in (1, 2, 3):  # as few columns as fit the height
            per_column = -(-len(rows) // columns)
            if max(sum(heights[i : i + per_column]) for i in range(0, len(rows), per_column)) <= room:
                break
        else:  # still too low (2x in the smallest window): the subtitle gives way to the buttons
            top -= len(self.subtitle) * line
            self.subtitle = []
        bw = min(g.px(440), (w - 2 * pad - (columns - 1) * gap) // columns)
        left = (w - (columns * bw + (columns - 1) * gap)) // 2
        self.buttons_top = top
        self.paper_menu = None
        self.paper_label_pos = None
        bottom = top
        for i, (name, command, tip, primary) in enumerate(rows):
            col, index = divmod(i, per_column)
            if index == 0:
                y = top
            x = left + col * (bw + gap)
            if name == "paper":
                self.paper_label_pos = (x, y)
                y += line
                menu_w = bw - self.button_width("Open") - gap
                self.paper_menu = self.add(
                    WideDropDown(names, self.paper_choice, pygame.Rect(x, y, menu_w, bh), g.manager)
                )
                self.button(
                    (x + menu_w + gap, y, bw - menu_w - gap, bh),
                    "Open",
                    self.open_paper,
                    "open this paper environment",
                )
            elif name == "scale":
                half = (bw - gap) // 2
                self.scale_menu = self.add(
                    WideDropDown(
                        list(SCALE_LABELS.values()),
                        SCALE_LABELS[g.ui_scale],
                        pygame.Rect(x, y, half, bh),
                        g.manager,
                    )
                )
                self.button(
                    (x + half + gap, y, bw - half - gap, bh), "Full screen", g.toggle_fullscreen, "F11"
                )
            else:
                button = self.button((x, y, bw, bh), name, command, tooltip=tip, primary=primary)
                if primary:
                    self.new_button = button
            y += bh + gap
            bottom = max(bottom, y)
        self.bottom = bottom

    # ------------------------------------------------------------------ autosave
    def offer_restore(self) -> None:
        """Once per start: offer the autosaves (maze, training), in one dialog when there are
        both; damaged ones get a message."""
        g, saver = self.game, self.game.autosave
        if saver is None or saver.offered:
            return
        saver.offered = True
        maze = restored = None
        if saver.has_maze() and not saver.was_declined("maze"):
            try:
                maze = saver.load_maze()
            except AutosaveError as exc:
                self._offer_discard(f"The autosaved maze cannot be restored: {exc}.", saver.drop_maze)
        folder = saver.training_folder()
        if folder is not None and not saver.was_declined("train"):
            try:
                restored = saver.load_training()
            except AutosaveError as exc:
                self._offer_discard(f"The autosaved training cannot be restored: {exc}.", saver.drop_training)
        maze_words = (
            maze
            and f"the maze you were editing: {maze.name}, {maze.rows} x {maze.cols} ({_saved_when(saver.maze_path)})"
        )
        train_words = (
            restored
            and f"the training in progress: {restored.describe()} ({_saved_when(folder / 'run.yaml')})"
        )

        def open_maze() -> None:
            self.game.open_scene("editor", maze=maze, from_autosave=True)

        def both() -> None:  # the training over the editor, so Back returns to the maze
            open_maze()
            self._continue_training(restored)

        def maze_only() -> None:
            open_maze()
            saver.decline("train")

        def training_only() -> None:
            saver.decline("maze")
            self._continue_training(restored)

        def neither() -> None:
            saver.decline("maze")
            saver.decline("train")

        if maze is not None and restored is not None:
            # one question for one interrupted piece of work (a maze painted, then trained)
            g.ask(
                f"The app stopped while you were working. Restore {maze_words}, and continue {train_words}?",
                [
                    ("Restore both", both),
                    ("Only the maze", maze_only),
                    ("Only the training", training_only),
                    ("Neither", neither),
                ],
                title="Restore your work",
            )
        elif maze is not None:
            g.confirm(
                f"Restore {maze_words}?",
                open_maze,
                lambda: saver.decline("maze"),
                title="Restore the maze",
                action="Restore",
            )
        elif restored is not None:
            g.confirm(
                f"Continue {train_words}?",
                lambda: self._continue_training(restored),
                lambda: saver.decline("train"),
                title="Restore the training",
                action="Continue",
            )

    def _offer_discard(self, text: str, drop) -> None:
        """A damaged autosave: discard it here (no folder to find and delete by hand), or keep
        the files as they are (Esc) and be asked again at the next start."""

        def discard() -> None:
            try:
                drop()
            except OSError as exc:
                self.game.notify(f"cannot remove the autosave: {exc.strerror or exc}", error=True)

        self.game.ask(
            f"{text} Discard it, or keep the files as they are?",
            [("Discard it", discard), ("Keep the files", None)],
            title="Damaged autosave",
            primary=None,
        )

    def _continue_training(self, restored) -> None:
        if self.game.try_open_scene("train", "Damaged autosave", restored=restored) is not None:
            self.game.notify(f"training restored: {restored.describe()}")

    # ------------------------------------------------------------------ actions
    def new_random(self) -> None:
        """A random solvable maze in the editor."""
        seed = self.game.rng.randrange(1_000_000)
        maze = generate_maze(12, 12, n_dynamic=1, seed=seed)
        self._edit(maze)

    def new_blank(self) -> None:
        """An empty grid in the editor."""
        self._edit(None)

    def _edit(self, maze: Maze | None, path: Path | None = None) -> None:
        self.game.open_scene("editor", maze=maze, path=path)

    def open_maze(self) -> None:
        """Pick a maze file."""
        self.game.open_file_dialog(
            "Open a maze (.yaml)",
            self.open_maze_path,
            initial=self.game.mazes_dir,
            suffixes={".yaml", ".yml"},
        )

    def open_maze_path(self, path: Path) -> None:
        """Load ``path`` into the editor; a bad file is reported, not raised."""
        try:
            maze = Maze.load(path)
        except MazeError as exc:
            self.game.notify(str(exc), seconds=10, error=True)
            return
        self._edit(maze, path)

    def open_paper(self, name: str | None = None) -> None:
        """Open a paper environment (env-01 … env-11-k3) in the editor."""
        name = name or self.paper_choice
        self.open_maze_path(paper_dir() / f"{name}.yaml")

    def open_run(self) -> None:
        """Pick a run folder."""
        runs = self.game.runs_dir
        self.game.open_file_dialog(
            "Open a run folder",
            self.open_run_path,
            initial=runs if runs.is_dir() else project_root(),
            directories=True,
        )

    def open_run_path(self, path: Path) -> None:
        """Open the run folder ``path`` (or the folder of a file in it) in the replay scene."""
        path = Path(path)
        if path.is_file():
            path = path.parent
        self.game.try_open_scene("replay", "Cannot open the run", run_dir=path)

    def back(self) -> None:
        """Esc on the menu does nothing (Quit closes the app)."""

    def handle_event(self, event, consumed: bool) -> None:
        """Drop-down choices and shortcut keys."""
        if event.type == pygame_gui.UI_DROP_DOWN_MENU_CHANGED:
            if event.ui_element is self.paper_menu:
                self.paper_choice = event.text
            elif event.ui_element is self.scale_menu:
                scale = {v: k for k, v in SCALE_LABELS.items()}.get(event.text)
                if scale:
                    self.game.set_ui_scale(scale)
        elif event.type == pygame.KEYDOWN:
            if event.key == pygame.K_n:
                self.new_random()
            elif event.key == pygame.K_b:
                self.new_blank()
            elif event.key == pygame.K_o:
                self.open_maze()

    def draw(self, surface: pygame.Surface) -> None:
        """Title, subtitle, the paper label and the keys line, where ``build`` measured room for them."""
        g = self.game
        w = g.size[0]
        body = g.px(SIZE_BODY)
        line = g.text.font(body).get_linesize()
        y = g.px(16)
        g.text.draw(
            surface, "DDQNA Maze Lab", (w // 2, y), g.px(SIZE_TITLE), ACCENT, bold=True, anchor="midtop"
        )
        y += self.title_h
        for text in self.subtitle:
            g.text.draw(surface, text, (w // 2, y), body, TEXT_DIM, anchor="midtop")
            y += line
        if self.paper_label_pos is not None:
            g.text.draw(surface, "paper environment", self.paper_label_pos, body, TEXT)
        y = self.bottom
        for text in self.footer:
            g.text.draw(surface, text, (w // 2, y), body, TEXT_DIM, anchor="midtop")
            y += line

    def help_lines(self) -> list[tuple[str, str]]:
        """Menu keys."""
        return [
            ("N", "Opens a new random 12 x 12 maze with one moving obstacle in the editor."),
            ("B", "Opens an empty 12 x 12 grid in the editor."),
            ("O", "Opens a maze file (.yaml) in the editor."),
        ]
