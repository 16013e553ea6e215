"""``TrainScene``: watch DDQNA (or DDQN*, DDQN) learn, one ``Trainer.step()`` at a time.

The training itself is a ``TrainController`` (pygame-free); this scene makes its widgets,
turns events into the controller's calls, asks before anything would throw the run away
(Restart, another algorithm, new settings: Save / Discard / Cancel), and hands drawing to
``TrainPanel``. With a maze family (a spec like ``random:10x10:count=200:seed=0`` or a folder
of maze files) the agent sees ``local`` observations and every episode draws a new maze.
"""

from __future__ import annotations

from pathlib import Path

import pygame
import pygame_gui

from agents.errors import AgentError
from agents.learning.config import DQN_ALGOS, AgentConfig
from app.forms import Field, FormWindow
from app.render import Viewport
from app.scenes.base import Scene
from app.scenes.train.controller import TrainController
from app.scenes.train.family import DEFAULT_FAMILY, load_family
from app.scenes.train.panel import TrainPanel
from app.widgets import project_root
from sim.maze import Maze, MazeError

#: Seconds (of frame time) between Q map recomputations.
Q_REFRESH_S = 0.25
#: Episodes "Train N more" adds by default.
MORE_EPISODES = 500
#: The settings a teacher changes, in the order the settings window shows them: (key, label).
TEACHER_SETTINGS = (
    ("episodes", "episodes"),
    ("epsilon_decay", "ε decay"),
    ("guidance_p", "A* p"),
    ("gamma", "discount γ"),
    ("learning_rate", "learning rate"),
    ("blocked_move", "blocked move"),
    ("action_mask", "action mask"),
)
#: The settings window's first page (the learning itself); the move rules go on the second.
FIRST_PAGE = ("episodes", "epsilon_decay", "guidance_p", "gamma", "learning_rate")
CHOICES = {"blocked_move": ("stay", "collide"), "action_mask": ("false", "true")}


#: Training on a family: the README's measured recipe for unseen mazes (91 % on 100 new mazes).
#: 2000 episodes, the one-maze default, leave a family agent near 9 %.
FAMILY_SETTINGS = {
    "obs": "local",
    "episodes": 30_000,
    "hidden": 128,
    "local_view": 9,
    "progress_reward": True,
    "guidance_decay": 0.999885,
}


def family_config(algo: str) -> AgentConfig:
    """``algo``'s settings for a maze family (the move mask on)."""
    settings = dict(FAMILY_SETTINGS, action_mask=True)
    if AgentConfig.for_algo(algo).reward != "shaped":
        settings.pop("progress_reward", None)  # a term of the shaped reward only
    return AgentConfig.for_algo(algo, **settings)


def runs_root() -> Path:
    """Where Ctrl+S writes runs: ``saves/runs`` of the project."""
    return project_root() / "saves" / "runs"


def teacher_settings() -> list[tuple[str, str]]:
    """The ``TEACHER_SETTINGS`` (key, label) pairs."""
    return list(TEACHER_SETTINGS)


class TrainScene(Scene):
    """Live training on one maze (or a family)."""

    name = "train"
    title = "train view"

    def __init__(
        self,
        game,
        maze: Maze | None = None,
        algo: str = "ddqna",
        seed: int = 0,
        episodes: int | None = None,
        runs_dir: str | Path | None = None,
        *,
        config: AgentConfig | None = None,
        trainer=None,
        family: list[Maze] | None = None,
        family_spec: str | None = None,
        controller: TrainController | None = None,
        restored=None,
    ):
        """``controller`` reopens a training kept from an earlier visit; ``restored`` (an
        ``app.autosave.RestoredTraining``) or ``config`` and ``trainer`` continue an autosave;
        ``episodes`` overrides the default episode count."""
        super().__init__(game)
        if restored is not None:
            maze, seed, config, trainer = restored.maze, restored.seed, restored.config, restored.trainer
            family, family_spec = restored.family, restored.family_spec
        import torch

        torch.set_num_threads(1)  # tiny networks: one thread is fastest and leaves the frame loop a core
        if controller is None:
            if config is None and episodes:
                config = AgentConfig.for_algo(
                    algo, episodes=int(episodes), **({"obs": "local"} if family else {})
                )
            controller = TrainController(
                maze, algo, seed, config=config, trainer=trainer, family=family, family_spec=family_spec
            )
        self.controller = controller
        self.runs_dir = Path(runs_dir) if runs_dir else Path(getattr(game, "runs_dir", runs_root()))
        self.show_astar, self.show_q, self.show_trail = True, False, True
        self.more_episodes = MORE_EPISODES
        #: What the settings pages hold while the teacher moves between them.
        self.settings_draft: dict[str, str] = {}
        self.family_text = controller.family_spec or DEFAULT_FAMILY
        self.panel = TrainPanel(self)
        self.q_pinned = None
        self.hover = None
        self._q_at = -1e9
        self._autosaved_key: tuple[int, int] | None = None
        if restored is not None:
            controller.train_seconds = restored.train_seconds

    @classmethod
    def resume(cls, game, restored) -> "TrainScene":
        """The train scene of a restored autosave (``app.autosave.RestoredTraining``), paused."""
        return cls(game, restored=restored)

    # the controller's state under the names the rest of the app (and its tests) use
    trainer = property(lambda self: self.controller.trainer, doc="The controller's trainer.")
    config = property(lambda self: self.controller.config, doc="The run's settings.")
    algo = property(lambda self: self.controller.algo, doc="The run's algorithm.")
    run = property(lambda self: self.controller.run, doc="The trainer's only run.")
    maze = property(lambda self: self.controller.maze, doc="The maze on screen.")
    family = property(lambda self: self.controller.family, doc="The maze family, or None.")
    saved_dir = property(lambda self: self.controller.saved_dir, doc="The folder of the last save.")
    family_spec = property(lambda self: self.controller.family_spec, doc="The family's spec, or None.")
    last = property(lambda self: self.controller.last, doc="The last StepResult.")
    rewards = property(lambda self: self.controller.rewards, doc="Reward per finished episode.")
    goal_rate = property(
        lambda self: self.controller.goal_rate, doc="Training goal rate (last 100) per episode."
    )

    @property
    def playing(self) -> bool:
        """True while training runs."""
        return self.controller.playing

    @playing.setter
    def playing(self, value: bool) -> None:
        self.controller.playing = bool(value)

    def step_once(self) -> bool:
        """One ``Trainer.step()`` (False when the run has finished)."""
        return self.controller.step_once()

    # ------------------------------------------------------------------ asking before losing work
    def unsaved_work(self) -> str | None:
        """A sentence about the unsaved training, or None when nothing would be lost."""
        c = self.controller
        return f"The training ({c.describe()}) is not saved." if c.unsaved() else None

    def guard(self, what: str, action) -> None:
        """Run ``action`` now, or after Save / Discard when the run is unsaved (Cancel keeps it)."""
        if not self.controller.unsaved():
            action()
            return

        def save_then() -> None:
            if self.save_run() is not None:
                action()

        self.game.ask(
            f"{self.unsaved_work()} {what} starts a new run from episode 1: save this one first, "
            "or discard it?",
            [("Save run", save_then), ("Discard run", action), ("Cancel", None)],
            title="Unsaved training",
        )

    def restart(self, algo: str | None = None, config: AgentConfig | None = None) -> None:
        """A new run (no question: callers go through ``guard``)."""
        playing = self.controller.playing
        self.controller.restart(algo, config=config)
        self.controller.playing = playing
        self.rebuild()
        self.game.notify(f"training restarted: {self.controller.describe()}")

    def choose_algo_restart(self) -> None:
        """R / Restart: a new run with the same settings, after asking."""
        self.guard("Restart", lambda: self.restart(config=self.config.replace(episodes=self.config.episodes)))

    def choose_algo(self, algo: str) -> None:
        """Another algorithm from the menu: a new run, after asking (Cancel shows the old one again)."""
        if algo not in DQN_ALGOS or algo == self.algo:
            return
        if self.controller.unsaved():
            self.rebuild()  # the menu shows the running algorithm until the question is answered
        self.guard(f"Switch to {algo}", lambda: self.restart(algo))

    # ------------------------------------------------------------------ buttons and keys
    def play_pause(self) -> None:
        """Space, or "Train N more" once the run has finished."""
        c = self.controller
        if c.finished:
            self.train_more()
            return
        c.play_pause()

    def train_more(self) -> None:
        """Give a finished run ``more_episodes`` more and play on."""
        c = self.controller
        c.extend(self.more_episodes)
        c.playing = True
        self.rebuild()
        self.game.notify(f"training on to episode {c.config.episodes}")

    def _finished_note(self) -> None:
        c = self.controller
        self.game.notify(
            f"training finished ({c.episodes_done} episodes): Train {self.more_episodes} more, or Save run",
            seconds=6,
        )

    def single_step(self) -> None:
        """N: one step, paused."""
        if not self.controller.single_step():
            self._finished_note()

    def finish_episode(self) -> None:
        """E: run to the end of this episode (within the frame budget), then pause."""
        if not self.controller.finish_episode():
            self._finished_note()

    def set_speed(self, index: int) -> None:
        """Choose a speed from ``SPEEDS``."""
        self.controller.set_speed(index)
        if self.active and int(self.speed_slider.get_current_value()) != self.controller.speed_index:
            self.speed_slider.set_current_value(self.controller.speed_index)

    def set_p(self, p: float) -> None:
        """The A* probability p, from the next step on."""
        self.controller.set_p(p)

    def toggle(self, what: str) -> None:
        """Flip an overlay: 'astar', 'q' or 'trail'."""
        attr = f"show_{what}"
        setattr(self, attr, not getattr(self, attr))
        if what == "q" and self.show_q:
            self._q_at = -1e9
        self._update_toggle_buttons()

    def save_run(self) -> Path | None:
        """Ctrl+S: write the run folder like the ``train`` command; problems are shown, not raised."""
        try:
            out = self.controller.save_run(self.runs_dir)
        except (OSError, AgentError) as exc:
            self.game.notify(f"cannot save the run: {exc}", seconds=8, error=True)
            return None
        self.game.notify(f"run saved to {out} ({len(self.run.history)} episodes)")
        return out

    def open_replay(self) -> None:
        """Open the run in the replay scene (saving it first when it changed)."""
        out = self.saved_dir if (self.saved_dir and not self.controller.unsaved()) else self.save_run()
        if out is None:
            return
        self.game.try_open_scene("replay", "Cannot open the run", run_dir=out)

    # ------------------------------------------------------------------ family and settings
    def use_family(self, spec: str | None) -> bool:
        """Train on the maze family ``spec`` (``None``: on the one maze again), after asking; a bad spec is shown."""
        c = self.controller
        if spec is not None:
            try:
                family, spec = load_family(spec)
            except MazeError as exc:
                self.game.show_message(str(exc), title="Cannot use this maze family")
                return False

            def switch() -> None:
                c.family, c.family_spec, self.family_text = family, spec, spec
                self.restart(config=family_config(self.algo))
                self.game.notify(
                    f"{c.config.episodes} episodes on {len(family)} mazes (local view {c.config.local_view}): "
                    "the README's recipe for unseen mazes",
                    seconds=8,
                )
        else:

            def switch() -> None:
                c.family = c.family_spec = None
                self.restart(self.algo)

        self.guard("Change the mazes", switch)
        return True

    def toggle_family(self) -> None:
        """Train on the family in the settings, or back on the one maze."""
        self.use_family(None if self.family else self.family_text)

    def open_settings(self, page: str = "agent") -> None:
        """The settings window, two pages: the agent's settings with their defaults, and the tests and
        mazes; "Train with these settings" applies both pages."""
        defaults = AgentConfig.for_algo(self.algo)
        c = self.controller

        def shown(value) -> str:
            return (
                str(value).lower()
                if isinstance(value, bool)
                else f"{value:g}"
                if isinstance(value, float)
                else str(value)
            )

        values = {key: shown(getattr(self.config, key)) for key, _ in teacher_settings()}
        values.update(
            eval_every=str(c.eval_every),
            eval_episodes=str(c.eval_episodes),
            more=str(self.more_episodes),
            family=self.family_text,
        )
        values.update(self.settings_draft)
        settings = [
            (key, label) for key, label in teacher_settings() if (key in FIRST_PAGE) == (page == "agent")
        ]
        fields = [
            Field(key, f"{label} (default {shown(getattr(defaults, key))})", values[key], CHOICES.get(key))
            for key, label in settings
        ]
        if page == "agent":
            other = ("Tests and mazes…", lambda v: self._switch_page(v, "tests"))
        else:
            fields += [
                Field("eval_every", "test every K (default 50; 0 off)", values["eval_every"]),
                Field("eval_episodes", "test episodes (default 10)", values["eval_episodes"]),
                Field("more", f"Train N more (default {MORE_EPISODES})", values["more"]),
                Field("family", "maze family", values["family"]),
            ]
            family_label = "Train on one maze" if self.family else "Train on the family"
            other = (family_label, self._family_from_form)
        title = "Training settings" if page == "agent" else "Moves, tests and mazes"
        self.game.open_window(
            FormWindow(
                self.game,
                title,
                fields,
                [("Train with these settings", self.apply_settings), other, ("Cancel", self._drop_draft)],
                entry_width=120,
            )
        )

    def _switch_page(self, values: dict[str, str], page: str) -> None:
        self.settings_draft.update(values)
        self.open_settings(page)

    def _drop_draft(self, values: dict[str, str]) -> None:
        self.settings_draft = {}

    def _family_from_form(self, values: dict[str, str]) -> None:
        self.family_text = values.get("family", self.family_text).strip() or DEFAULT_FAMILY
        self.toggle_family()

    def settings_from(self, values: dict[str, str]) -> tuple[AgentConfig, int, int, int]:
        """(config, eval every, eval episodes, more) from the form's text; ``AgentError`` / ``ValueError`` when bad."""
        changes = {}
        for key, _ in teacher_settings():
            text = values[key].strip()
            current = getattr(self.config, key)
            if isinstance(current, bool):
                changes[key] = text.lower() == "true"
            elif isinstance(current, int):
                changes[key] = int(text)
            elif isinstance(current, float):
                changes[key] = float(text)
            else:
                changes[key] = text
        every, episodes, more = int(values["eval_every"]), int(values["eval_episodes"]), int(values["more"])
        if every < 0 or not 1 <= episodes <= 1000 or more < 1:
            raise ValueError(
                "test every K must be 0 or more, test episodes 1 to 1000, 'Train N more' at least 1"
            )
        return self.config.replace(**changes), every, episodes, more

    def apply_settings(self, values: dict[str, str]):
        """Train: check the settings, then (after asking) a new run with them; a bad value keeps the window open."""
        c = self.controller
        values = (
            {
                key: str(getattr(self.config, key)).lower()
                if isinstance(getattr(self.config, key), bool)
                else str(getattr(self.config, key))
                for key, _ in teacher_settings()
            }
            | {
                "eval_every": str(c.eval_every),
                "eval_episodes": str(c.eval_episodes),
                "more": str(self.more_episodes),
                "family": self.family_text,
            }
            | self.settings_draft
            | values
        )
        try:
            config, every, episodes, more = self.settings_from(values)
        except (AgentError, ValueError) as exc:
            self.game.notify(f"settings: {exc}", seconds=10, error=True)
            return False
        self.family_text = values.get("family", self.family_text).strip() or self.family_text
        self.more_episodes = more
        self.settings_draft = {}

        def apply() -> None:
            self.controller.eval_every, self.controller.eval_episodes = every, episodes
            self.restart(config=config)

        self.guard("Train with the new settings", apply)
        return None

    # ------------------------------------------------------------------ saving and life cycle
    def autosave(self, saver) -> Path | None:
        """Write the training to ``saver``'s folder (a run folder and a checkpoint) if it moved on."""
        from agents.learning.checkpoint import save_checkpoint
        from agents.runs.folder import write_run

        c, state = self.controller, self.run
        key = (id(c.trainer), state.env_steps)
        if state.env_steps == 0 or key == self._autosaved_key:
            return None

        def write(folder: Path) -> None:
            write_run(
                folder,
                maze=c.first_maze,
                config=c.config,
                seed=c.seed,
                weights=c.trainer.weights(0),
                history=list(state.history),
                train_stats=c.train_stats(),
                plot=False,
                family=c.family_spec,
                evaluation=list(c.eval_rows) or None,
            )
            save_checkpoint(c.trainer, folder / "checkpoint")

        path = saver.save_training(write)
        self._autosaved_key = key
        return path

    def close(self) -> None:
        """Leaving for good (Back): the game keeps the training, so the editor's Train can continue it."""
        self.controller.playing = False
        self.game.kept_training = self.controller

    # ------------------------------------------------------------------ widgets
    def build(self) -> None:
        """Toolbar, sliders and side panel for the window size and UI scale (``layout.build_train_widgets``)."""
        from app.scenes.train.layout import build_train_widgets

        build_train_widgets(self)
        self._update_toggle_buttons()

    def _update_toggle_buttons(self) -> None:
        for what, button in getattr(self, "toggle_buttons", {}).items():
            button.select() if getattr(self, f"show_{what}") else button.unselect()

    @property
    def viewport(self) -> Viewport:
        """Where the grid is drawn."""
        return Viewport.fit(self.maze_rect, self.maze.rows, self.maze.cols)

    def handle_event(self, event, consumed: bool) -> None:
        """Widgets' events, the mouse over the maze and the train keys."""
        if event.type == pygame_gui.UI_DROP_DOWN_MENU_CHANGED and event.ui_element is self.algo_menu:
            self.choose_algo(event.text)
        elif event.type == pygame_gui.UI_HORIZONTAL_SLIDER_MOVED:
            if event.ui_element is self.speed_slider:
                self.set_speed(int(round(event.value)))
            elif event.ui_element is self.p_slider:
                self.set_p(event.value)
        elif event.type == pygame.MOUSEMOTION:
            self.hover = self.viewport.cell_at(event.pos)
        elif event.type == pygame.MOUSEBUTTONDOWN and event.button == 1 and not consumed:
            cell = self.viewport.cell_at(event.pos)
            if cell is not None and self.show_q:
                self.q_pinned = None if cell == self.q_pinned else cell
        elif event.type == pygame.MOUSEWHEEL:
            self.panel.text.on_wheel(pygame.mouse.get_pos(), event.y)
        elif event.type == pygame.KEYDOWN:
            self._key(event)

    def _key(self, event) -> None:
        ctrl = event.mod & (pygame.KMOD_CTRL | pygame.KMOD_META)
        key = event.key
        actions = {
            pygame.K_SPACE: self.play_pause,
            pygame.K_n: self.single_step,
            pygame.K_e: self.finish_episode,
            pygame.K_a: lambda: self.toggle("astar"),
            pygame.K_q: lambda: self.toggle("q"),
            pygame.K_t: lambda: self.toggle("trail"),
            pygame.K_r: self.choose_algo_restart,
        }
        if ctrl and key == pygame.K_s:
            self.save_run()
        elif ctrl:
            return
        elif key in actions:
            actions[key]()
        elif key in (pygame.K_PLUS, pygame.K_EQUALS, pygame.K_KP_PLUS, pygame.K_RIGHTBRACKET):
            self.set_speed(self.controller.speed_index + 1)
        elif key in (pygame.K_MINUS, pygame.K_KP_MINUS, pygame.K_LEFTBRACKET):
            self.set_speed(self.controller.speed_index - 1)

    # ------------------------------------------------------------------ per frame
    def update(self, dt: float) -> None:
        """Step the controller; refresh the Q map a few times a second when it is shown."""
        self.controller.update(dt)
        # the frame's dt, not the wall clock: a slow frame does not make every frame recompute
        self._q_age = getattr(self, "_q_age", 0.0) + dt
        if self.show_q and (self._q_age >= Q_REFRESH_S or self._q_at < 0):
            self.compute_q()
            self._q_at, self._q_age = 0.0, 0.0

    def compute_q(self) -> None:
        """The Q map now (tests)."""
        self.controller.q_table()
        self.panel.q_changed()

    @property
    def q_grid(self):
        """(max Q, greedy action) per cell, or None before the first Q map."""
        grid = self.controller.q_grid
        return None if grid is None else grid[:2]

    def draw(self, surface: pygame.Surface) -> None:
        """Maze, overlays, the panel and the slider labels."""
        finished = self.controller.finished
        label = (
            f"Train {self.more_episodes} more"
            if finished
            else ("Pause" if (self.playing or self.controller.to_episode_end) else "Play")
        )
        if self.play_button.text != label:
            self.play_button.set_text(label)
        self.panel.draw(surface)

    def help_lines(self) -> list[tuple[str, str]]:
        """Train keys."""
        return [
            ("Space", "play / pause training (a finished run: train more)"),
            ("N", "one step"),
            ("E", "run to the end of the episode"),
            ("+ / −", "faster / slower (1 step/s … max)"),
            ("A", "A* path from the agent's cell"),
            ("Q", "Q-value heatmap and greedy arrows (click a cell: its eight values)"),
            ("T", "the agent's trail this episode"),
            ("R", "restart training (asks first when the run is not saved)"),
            ("Ctrl+S", "save the run (like the train command)"),
            ("Settings…", "episodes, ε decay, p, γ, learning rate, tests, maze family"),
        ]
