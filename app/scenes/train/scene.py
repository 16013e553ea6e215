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
from agents.learning.algorithms import is_dqn
from agents.learning.config import AgentConfig
from agents.learning.presets import PRESETS, app_default, preset_config
from agents.runs.folder import write_run
from app import project_root
from app.scenes.base import Scene
from app.scenes.train.controller import WATCH_EPISODES, TrainController, speed_index
from app.scenes.train.family import DEFAULT_FAMILY, TrainFamily, family_config
from app.scenes.train.keys import TRAIN_KEYS, WATCH_KEYS
from app.scenes.train.layout import build_train_widgets
from app.scenes.train.panel import TrainPanel
from app.scenes.train.settings import MORE_EPISODES, TrainSettings
from app.ui.maze_view import Viewport
from app.ui.wording import menu_choice, menu_options, run_title, seeing_finished
from sim.maze import Maze

#: Seconds (of frame time) between Q map recomputations.
Q_REFRESH_S = 0.25


def runs_root() -> Path:
    """Where Ctrl+S writes runs: ``saves/runs`` of the project."""
    return project_root() / "saves" / "runs"


class TrainScene(TrainSettings, TrainFamily, Scene):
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
                config = (
                    AgentConfig.for_algo(algo, episodes=int(episodes), obs="local")
                    if family
                    else app_default(algo, episodes=int(episodes))
                )
            controller = TrainController(
                maze, algo, seed, config=config, trainer=trainer, family=family, family_spec=family_spec
            )
            settings = getattr(game, "settings", None)
            if settings is not None and settings.has_speed:  # the speed of the last session
                controller.set_speed(speed_index(settings.speed))
        self.controller = controller
        self.runs_dir = Path(runs_dir) if runs_dir else Path(getattr(game, "runs_dir", runs_root()))
        self.show_astar, self.show_q, self.show_trail = True, False, True
        #: The side panel's details (reward terms, moves, colours): None follows the UI scale
        #: (open at 1x, closed on a projector at 1.5x and 2x, where the maze and the key numbers need the room).
        self.show_details: bool | None = None
        self.more_episodes = WATCH_EPISODES if controller.watching else MORE_EPISODES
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
            controller.restore_evaluation(restored.evaluation)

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
        """R / Restart: a new run with the same settings, after asking (not for a watched agent,
        whose network a new run would replace by an untrained one)."""
        if self.controller.watching:
            return
        self.guard("Restart", lambda: self.restart(config=self.config.replace(episodes=self.config.episodes)))

    def choose_algo(self, choice: str) -> None:
        """Another entry of the menu (an algorithm id, or a preset: ``classroom``, ``paper``): a new
        run with its settings, after asking (Cancel shows the old one again)."""
        if choice in PRESETS:
            config = preset_config(choice)
        elif is_dqn(choice):
            config = app_default(choice)
        else:
            return  # "own settings": what runs now
        if self.family:
            config = family_config(config.algo)
        if menu_choice(config) == menu_choice(self.config):
            return
        if self.controller.unsaved():
            self.rebuild()  # the menu shows the running algorithm until the question is answered
        self.guard(f"Switch to {run_title(config)}", lambda: self.restart(config=config))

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
        self.game.notify(f"{'running' if c.watching else 'training'} on to episode {c.config.episodes}")

    def _finished_note(self) -> None:
        c, more = self.controller, self.more_episodes
        done = f"training finished ({c.episodes_done} episodes): Train {more} more, or Save run"
        self.game.notify(seeing_finished(c.episodes_done, more) if c.watching else done, seconds=6)

    def single_step(self) -> None:
        """N: one step, paused."""
        if not self.controller.single_step():
            self._finished_note()

    def finish_episode(self) -> None:
        """E: run to the end of this episode (within the frame budget), then pause."""
        if not self.controller.finish_episode():
            self._finished_note()

    def set_speed(self, index: int) -> None:
        """Choose a speed from ``SPEEDS`` (kept for the next start)."""
        self.controller.set_speed(index)
        self.game.remember(speed=self.controller.speed)
        slider = getattr(self, "speed_slider", None)
        if (
            self.active
            and slider is not None
            and int(slider.get_current_value()) != self.controller.speed_index
        ):
            slider.set_current_value(self.controller.speed_index)

    def set_p(self, p: float) -> None:
        """The A* probability p, from the next step on."""
        self.controller.set_p(p)

    @property
    def more_label(self) -> str:
        """The Play button of a finished run (short on a projector, where the toolbar is a narrow column;
        the status line says how many episodes more)."""
        verb = "Run" if self.controller.watching else "Train"
        return f"{verb} on" if self.projector else f"{verb} {self.more_episodes} more"

    @property
    def details_open(self) -> bool:
        """True when the side panel shows its details section."""
        return self.game.ui_scale < 1.5 if self.show_details is None else self.show_details

    def toggle_details(self) -> None:
        """D / the Details button: open or close the side panel's details."""
        self.show_details = not self.details_open
        self._update_toggle_buttons()

    def toggle(self, what: str) -> None:
        """Flip an overlay: 'astar', 'q' or 'trail'."""
        attr = f"show_{what}"
        setattr(self, attr, not getattr(self, attr))
        if what == "q" and self.show_q:
            self._q_at = -1e9
        self._update_toggle_buttons()

    def save_run(self) -> Path | None:
        """Ctrl+S: write the run folder like the ``train`` command; problems are shown, not raised
        (a watched agent learnt nothing here: there is nothing to save)."""
        if self.controller.watching:
            self.game.notify("the seeing agent learns nothing here: there is no run to save")
            return None
        try:
            out = self.controller.save_run(self.runs_dir)
        except (OSError, AgentError) as exc:
            self.game.notify(f"cannot save the run: {exc}", seconds=8, error=True)
            return None
        self.game.notify(f"run saved to {out} ({len(self.run.history)} episodes)")
        return out

    def open_replay(self) -> None:
        """Open the run in the replay scene (saving it first when it changed) and, when it has no
        test episodes yet, start them: the button says "save and test the run"."""
        out = self.saved_dir if (self.saved_dir and not self.controller.unsaved()) else self.save_run()
        if out is None:
            return
        replay = self.game.try_open_scene("replay", "Cannot open the run", run_dir=out)
        if replay is not None and not replay.episodes:
            replay.run_tests()

    # ------------------------------------------------------------------ family and settings
    # ------------------------------------------------------------------ saving and life cycle
    def autosave(self, saver) -> Path | None:
        """Write the training to ``saver``'s folder (a run folder and a checkpoint) if it moved on."""
        c, state = self.controller, self.run
        key = (id(c.trainer), state.env_steps)
        # a watched agent is no training to restore (and must not replace the autosave of one)
        if c.watching or state.env_steps == 0 or key == self._autosaved_key:
            return None
        if c.finished and not c.unsaved():
            # done and saved as a run: nothing is left to continue, so no question at the next start
            saver.drop_training()
            self._autosaved_key = key
            return None
        c.finish_evaluation()  # a test running beside training: its point belongs in eval.csv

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
                started_from=state.started_from,  # what the restored run says it started from
            )
            c.checkpoint_hook(folder / "checkpoint").save(c.trainer)

        path = saver.save_training(write)
        self._autosaved_key = key
        return path

    def close(self) -> None:
        """Leaving for good (Back): the game keeps the training, so the editor's Train can continue it
        (a watched agent is no training: a training kept before it stays kept)."""
        self.controller.playing = False
        if not self.controller.watching:
            self.game.kept_training = self.controller

    # ------------------------------------------------------------------ widgets
    def build(self) -> None:
        """Toolbar, sliders and side panel for the window size and UI scale (``layout.build_train_widgets``)."""
        build_train_widgets(self)
        self._update_toggle_buttons()

    def _update_toggle_buttons(self) -> None:
        for what, button in getattr(self, "toggle_buttons", {}).items():
            button.select() if getattr(self, f"show_{what}") else button.unselect()
        details = getattr(self, "details_button", None)
        if details is not None:
            details.select() if self.details_open else details.unselect()

    @property
    def viewport(self) -> Viewport:
        """Where the grid is drawn."""
        return Viewport.fit(self.maze_rect, self.maze.rows, self.maze.cols)

    def handle_event(self, event, consumed: bool) -> None:
        """Widgets' events, the mouse over the maze and the train keys."""
        if event.type == pygame_gui.UI_DROP_DOWN_MENU_CHANGED and event.ui_element is self.algo_menu:
            labels = {label: choice for choice, label in menu_options(self.config)}
            self.choose_algo(labels.get(event.text, event.text))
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
            self.panel.on_wheel(pygame.mouse.get_pos(), event.y)
        elif event.type == pygame.KEYDOWN:
            self._key(event)

    def _key(self, event) -> None:
        TRAIN_KEYS.run(self, event.key, event.mod)

    def faster(self) -> None:
        """+: the next speed of ``SPEEDS``."""
        self.set_speed(self.controller.speed_index + 1)

    def slower(self) -> None:
        """−: the previous speed of ``SPEEDS``."""
        self.set_speed(self.controller.speed_index - 1)

    # ------------------------------------------------------------------ per frame
    def update(self, dt: float) -> None:
        """Step the controller; refresh the Q map a few times a second when it is shown.

        Behind a question window (quit, restart) the training waits: the answer is about the
        run the question describes."""
        if self.game.modal is not None:
            return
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
            self.more_label
            if finished
            else ("Pause" if (self.playing or self.controller.to_episode_end) else "Play")
        )
        if self.play_button.text != label:
            self.play_button.set_text(label)
        self.panel.draw(surface)

    def help_lines(self) -> list[tuple[str, str]]:
        """Train keys (a watched agent's: ``WATCH_KEYS``)."""
        return (WATCH_KEYS if self.controller.watching else TRAIN_KEYS).help_lines()
