"""``TrainScene``: watch DDQNA (or DDQN*, DDQN) learn, one ``Trainer.step()`` at a time.

Training runs the same ``Trainer.step()`` as the ``train`` command, from the frame loop under
a time budget: at a set speed a fixed-step accumulator decides how many steps this frame
owes (1 step/s up); at the fastest speed the scene steps until ~60 % of a 60 Hz frame is
used. Overlays: the agent's trail, the A* path from the agent's cell (A), a Q heatmap with
greedy arrows (Q, recomputed a few times a second, not every frame), the last action in the
colour of its source, and the last step's reward broken into the terms of paper Eq. 1.

With a maze family (issue 8: a spec like ``random:10x10:count=200:seed=0`` or a folder of maze
files, ``sim.families.parse_family``) the agent sees ``local`` observations and every episode
draws a new maze; the view follows the env's current maze.
"""
from __future__ import annotations

import time
from collections import deque
from pathlib import Path

import numpy as np
import pygame
import pygame_gui
from pygame_gui.elements import UIDropDownMenu, UIHorizontalSlider, UITextEntryLine

from agents.config import DQN_ALGOS, AgentConfig
from agents.errors import AgentError
from agents.trainer import SOURCES, Trainer
from app.plots import PlotPanel
from app.render import ASTAR_PATH, SOURCE_COLOURS, TRAIL, Viewport
from app.scenes.base import Scene
from app.widgets import (
    ACCENT, BAD, GOOD, SIZE_BODY, SIZE_HEAD, SIZE_SMALL, TEXT, TEXT_DIM, draw_panel, project_root,
)
from sim.constants import Action
from sim.maze import Maze, MazeError

#: Speed settings in env steps per second; ``None`` is "as fast as the frame budget allows".
SPEEDS = (1, 2, 5, 10, 30, 60, 120, 300, 1000, None)
#: Share of a 60 Hz frame spent stepping at the fastest speed.
STEP_BUDGET_S = 0.6 / 60.0
#: When drawing a frame takes longer than usual (a slow or busy machine), stepping still gets
#: 60 % of the frame (1.5 x the rest of it), up to this many seconds.
MAX_STEP_BUDGET_S = 0.020
#: Seconds between Q heatmap recomputations.
Q_REFRESH_S = 0.25
TERM_LABELS = (
    ("move", "move"), ("closer", "closer to goal"), ("near_obstacle", "nearer an obstacle"),
    ("revisit", "revisit"), ("step", "step (standard)"), ("goal", "goal reached"), ("collision", "collision"),
)
SOURCE_LABELS = {"random": "random", "astar": "A*", "network": "network"}
#: The family spec the entry starts with.
DEFAULT_FAMILY = "random:10x10:count=200:seed=0"
#: Most mazes the app generates or loads for a family (they are built before training starts;
#: the ``train --mazes`` command takes up to ``sim.families.MAX_FAMILY_SIZE``).
MAX_APP_FAMILY = 5000


def load_family(spec: str) -> tuple[list[Maze], str]:
    """The mazes of ``spec`` and the spec to store (a folder made absolute); ``MazeError`` when bad or too big."""
    from sim.families import parse_family

    spec = spec.strip()
    if not spec:
        raise MazeError(f"give a maze family: a folder of maze files or a spec like {DEFAULT_FAMILY}")
    if spec.startswith("random:"):
        counts = [part.partition("=")[2] for part in spec.split(":")[2:] if part.startswith("count=")]
        if counts and counts[-1].isdigit() and int(counts[-1]) > MAX_APP_FAMILY:
            raise MazeError(f"{spec}: the app trains on at most {MAX_APP_FAMILY} mazes; use the train command with --mazes for more")
    else:
        folder = Path(spec).expanduser()
        if folder.is_dir():
            if sum(1 for _ in zip(range(MAX_APP_FAMILY + 1), folder.glob("*.yaml"))) > MAX_APP_FAMILY:
                raise MazeError(f"{spec}: the app trains on at most {MAX_APP_FAMILY} mazes; use the train command with --mazes for more")
            spec = str(folder.resolve())
    return parse_family(spec), spec


def runs_root() -> Path:
    """Where Ctrl+S writes runs: ``saves/runs`` of the project."""
    return project_root() / "saves" / "runs"


class TrainScene(Scene):
    """Live training on one maze."""

    name = "train"
    title = "train view"

    def __init__(self, game, maze: Maze, algo: str = "ddqna", seed: int = 0, episodes: int | None = None,
                 runs_dir: str | Path | None = None, *, config: AgentConfig | None = None, trainer: Trainer | None = None,
                 family: list[Maze] | None = None, family_spec: str | None = None):
        """``config`` and ``trainer`` continue a training (a restored autosave); ``family`` (parsed
        from ``family_spec``) trains on a new maze of it every episode, ``maze`` being the first."""
        super().__init__(game)
        import torch

        torch.set_num_threads(1)  # tiny networks: one thread is fastest and leaves the frame loop a core
        maze.validate(source=maze.name)
        self.base_maze = maze
        self.family = family
        self.family_spec = family_spec if family else None
        self.seed = int(seed)
        self.episodes = episodes
        self.runs_dir = Path(runs_dir) if runs_dir else Path(getattr(game, "runs_dir", runs_root()))
        self.playing = False
        self.to_episode_end = False
        self.speed_index = 3
        self.accumulator = 0.0
        self.show_astar = True
        self.show_q = False
        self.show_trail = True
        self.plots = {
            "reward": PlotPanel("episode reward", (120, 170, 255), smooth=20),
            "goal": PlotPanel("goal rate, last 100 (%)", (90, 220, 120), y_range=(0, 100)),
            "steps": PlotPanel("steps per episode", (255, 170, 60), smooth=20),
        }
        self.saved_dir: Path | None = None
        self.family_text = family_spec or DEFAULT_FAMILY
        self._update_end: float | None = None
        self._other_s = 0.0
        self._autosaved_key: tuple[int, int] | None = None
        self.restart(config.algo if config else algo, config=config, trainer=trainer)

    @classmethod
    def resume(cls, game, restored) -> "TrainScene":
        """The train scene of a restored autosave (``app.autosave.RestoredTraining``), paused."""
        scene = cls(game, restored.maze, seed=restored.seed, config=restored.config, trainer=restored.trainer,
                    family=restored.family, family_spec=restored.family_spec)
        scene.train_seconds = restored.train_seconds
        return scene

    # ------------------------------------------------------------------ training
    def restart(self, algo: str, config: AgentConfig | None = None, trainer: Trainer | None = None) -> None:
        """A fresh trainer for ``algo`` (the settings of ``AgentConfig.for_algo``), or ``trainer`` to continue."""
        if config is None:
            overrides: dict = {"episodes": self.episodes} if self.episodes else {}
            if self.family:
                overrides["obs"] = "local"  # a family needs the maze-independent observation
            config = AgentConfig.for_algo(algo, **overrides)
        self.config = config
        self.algo = config.algo
        if trainer is None:
            if self.family:
                trainer = Trainer([self.family[0]], [config], [self.seed], families=[self.family])
            else:
                trainer = Trainer.single(self.base_maze, config, self.seed)
        self.trainer = trainer
        self.last = None
        self.last_record = None
        self.rewards: list[float] = []
        self.steps: list[int] = []
        self.goal_rate: list[float] = []
        self._recent_goals: deque[bool] = deque(maxlen=100)
        for record in self.run.history:  # a continued training shows its past episodes
            self._record(record)
        self.train_seconds = 0.0
        self._rate_window: deque[tuple[float, int]] = deque()
        self.steps_per_second = 0.0
        self.q_grid = None
        self._heat = None
        self._heat_key = None
        self._q_at = -1e9
        self.accumulator = 0.0
        self.to_episode_end = False

    @property
    def run(self):
        """The trainer's only run."""
        return self.trainer.runs[0]

    @property
    def maze(self) -> Maze:
        """The maze on screen: the env's, which a family run changes every episode."""
        return self.run.env.maze

    @property
    def first_maze(self) -> Maze:
        """The run's maze in ``run.yaml``: the one maze, or the family's first."""
        return self.family[0] if self.family else self.base_maze

    def use_family(self, spec: str | None) -> bool:
        """Restart training on the maze family ``spec`` (``None``: on the one maze again); a bad spec is shown, not raised."""
        if spec is not None:
            try:
                family, spec = load_family(spec)
            except MazeError as exc:
                self.game.show_message(str(exc), title="Cannot use this maze family")
                return False
            self.family, self.family_spec, self.family_text = family, spec, spec
        else:
            self.family = self.family_spec = None
        playing = self.playing
        self.restart(self.algo)
        self.playing = playing
        self.rebuild()
        if self.family:
            self.game.notify(f"training {self.algo} on {len(self.family)} mazes (local observations), a new one each episode")
        else:
            self.game.notify(f"training {self.algo} on {self.base_maze.name} again")
        return True

    def toggle_family(self) -> None:
        """The family button: train on the entry's family, or back on the one maze."""
        if self.family:
            self.use_family(None)
        else:
            text = self.family_entry.get_text() if self.active else self.family_text
            self.use_family(text)

    @property
    def speed(self) -> int | None:
        """Steps per second (``None``: as fast as possible)."""
        return SPEEDS[self.speed_index]

    def step_once(self) -> bool:
        """One ``Trainer.step()``; False when training has finished."""
        if self.trainer.finished:
            self.playing = self.to_episode_end = False
            return False
        start = time.perf_counter()
        results = self.trainer.step()
        self.train_seconds += time.perf_counter() - start
        if not results:
            return False
        result = results[0]
        self.last = result
        if result.episode_done:
            self._record(result.record)
            if self.to_episode_end:
                self.to_episode_end = False
                self.playing = False
        return True

    def _record(self, record: dict) -> None:
        """Add a finished episode's metrics row to the plots."""
        self.last_record = record
        self.rewards.append(float(record["reward"]))
        self.steps.append(int(record["steps"]))
        self._recent_goals.append(record["reason"] == "goal")
        self.goal_rate.append(100.0 * sum(self._recent_goals) / len(self._recent_goals))

    def update(self, dt: float) -> None:
        """Step the trainer for this frame: accumulator at a set speed, time budget at full speed."""
        now = time.perf_counter()
        if self._update_end is not None:  # the rest of the last frame: drawing, UI, events
            other = min(now - self._update_end, 0.1)
            self._other_s = 0.8 * self._other_s + 0.2 * other
        budget = min(max(STEP_BUDGET_S, 1.5 * self._other_s), MAX_STEP_BUDGET_S)
        if self.to_episode_end or (self.playing and self.speed is None):
            deadline = now + budget
            while self.step_once() and (self.to_episode_end or self.playing) and time.perf_counter() < deadline:
                pass
        elif self.playing:
            interval = 1.0 / self.speed
            self.accumulator += dt
            deadline = now + budget
            while self.accumulator >= interval and time.perf_counter() < deadline:
                self.accumulator -= interval
                if not self.step_once():
                    break
            self.accumulator = min(self.accumulator, interval)  # a backlog the budget could not pay is dropped
        total = self.trainer.runs[0].env_steps
        self._rate_window.append((now, total))
        while len(self._rate_window) > 2 and now - self._rate_window[0][0] > 1.0:
            self._rate_window.popleft()
        t0, s0 = self._rate_window[0]
        self.steps_per_second = (total - s0) / (now - t0) if now > t0 else 0.0
        if self.show_q and now - self._q_at >= Q_REFRESH_S:
            self.compute_q()
            self._q_at = now
        self._update_end = time.perf_counter()

    def compute_q(self) -> None:
        """Q values of every free cell (one batched forward) and the greedy action of each."""
        maze, env = self.maze, self.run.env
        free = np.argwhere(~maze.walls)
        cells = [(int(r), int(c)) for r, c in free]
        obs = np.stack([env.observation_at(cell) for cell in cells])
        q = self.trainer.q_values(0, obs)
        if self.config.action_mask:  # show the move the masked agent would take, not a blocked one
            masks = np.stack([env.action_mask(cell) for cell in cells])
            q = np.where(masks.astype(bool) | ~masks.astype(bool).any(1, keepdims=True), q, -np.inf)
        values = np.full(maze.shape, np.nan)
        greedy = np.zeros(maze.shape, dtype=np.int64)
        values[free[:, 0], free[:, 1]] = q.max(1)
        greedy[free[:, 0], free[:, 1]] = q.argmax(1)
        self.q_grid = (values, greedy)
        self._q_maze = maze
        self._heat = None

    def toggle(self, what: str) -> None:
        """Flip an overlay: 'astar', 'q' or 'trail'."""
        attr = f"show_{what}"
        setattr(self, attr, not getattr(self, attr))
        if what == "q" and self.show_q:
            self._q_at = -1e9
        self._update_toggle_buttons()

    def play_pause(self) -> None:
        """Space."""
        self.to_episode_end = False
        self.playing = not self.playing and not self.trainer.finished

    def single_step(self) -> None:
        """N: one step, paused."""
        self.playing = self.to_episode_end = False
        self.step_once()

    def finish_episode(self) -> None:
        """E: run to the end of this episode (within the frame budget), then pause."""
        if not self.trainer.finished:
            self.playing = False
            self.to_episode_end = True

    def set_speed(self, index: int) -> None:
        """Choose a speed from ``SPEEDS``."""
        self.speed_index = int(min(max(index, 0), len(SPEEDS) - 1))
        self.accumulator = 0.0
        if self.active and int(self.speed_slider.get_current_value()) != self.speed_index:
            self.speed_slider.set_current_value(self.speed_index)

    def set_p(self, p: float) -> None:
        """The A* probability p, from the next step on."""
        p = round(float(min(max(p, 0.0), 1.0)), 2)
        self.trainer.set_guidance_p(0, p)

    def choose_algo(self, algo: str) -> None:
        """Restart training with another algorithm."""
        if algo not in DQN_ALGOS or algo == self.algo:
            return
        playing = self.playing
        self.restart(algo)
        self.playing = playing
        self.rebuild()
        self.game.notify(f"training restarted with {algo}")

    def _train_stats(self) -> dict:
        state, wall = self.run, self.train_seconds
        return {"env_steps": state.env_steps, "updates": state.updates, "wall_seconds": wall,
                "steps_per_second": state.env_steps / wall if wall > 0 else 0.0}

    def save_run(self) -> Path | None:
        """Ctrl+S: write the run folder like the ``train`` command (``agents.runs.write_run``)."""
        from agents.runs import run_name, write_run

        state = self.run
        label = "family" if self.family else self.first_maze.name
        out = self.runs_dir / run_name(label, self.algo, self.seed)
        n = 1
        while out.exists():
            n += 1
            out = self.runs_dir / f"{run_name(label, self.algo, self.seed)}-{n}"
        config = self.config.replace(guidance_p=state.guidance_p) if state.guidance_p != self.config.guidance_p else self.config
        try:
            write_run(out, maze=self.first_maze, config=config, seed=self.seed, weights=self.trainer.weights(0),
                      history=list(state.history), train_stats=self._train_stats(), family=self.family_spec)
        except (OSError, AgentError) as exc:
            self.game.notify(f"cannot save the run: {exc}", seconds=8, error=True)
            return None
        self.saved_dir = out
        self.game.notify(f"run saved to {out} ({len(state.history)} episodes)")
        return out

    def autosave(self, saver) -> Path | None:
        """Write the training to ``saver``'s folder (a run folder and a checkpoint) if it moved on.

        ``run.yaml`` gets the config the trainer was built with; the checkpoint carries the
        live A* probability, so a restore rebuilds the same trainer and continues exactly.
        """
        from agents.checkpoint import save_checkpoint
        from agents.runs import write_run

        state = self.run
        key = (id(self.trainer), state.env_steps)
        if state.env_steps == 0 or key == self._autosaved_key:
            return None

        def write(folder: Path) -> None:
            write_run(folder, maze=self.first_maze, config=self.config, seed=self.seed, weights=self.trainer.weights(0),
                      history=list(state.history), train_stats=self._train_stats(), plot=False, family=self.family_spec)
            save_checkpoint(self.trainer, folder / "checkpoint")

        path = saver.save_training(write)
        self._autosaved_key = key
        return path

    def open_replay(self) -> None:
        """Open the last saved run (saving first when needed) in the replay scene."""
        out = self.saved_dir or self.save_run()
        if out is None:
            return
        from app.scenes.replay import open_replay

        open_replay(self.game, out)

    # ------------------------------------------------------------------ widgets
    def build(self) -> None:
        g = self.game
        w, h = g.size
        flow, pad, bh = self.toolbar()
        self.algo_menu = self.add(UIDropDownMenu(list(DQN_ALGOS), self.algo, flow.next(self.button_width("ddqn-star") + g.px(30)), g.manager))
        self.play_button = self.button(flow.next(self.button_width("Pause")), "Pause" if self.playing else "Play", self.play_pause, tooltip="Space")
        self.button(flow.next(self.button_width("Step")), "Step", self.single_step, tooltip="N")
        self.button(flow.next(self.button_width("End episode")), "End episode", self.finish_episode, tooltip="E")
        self.toggle_buttons = {}
        for what, label, key in (("astar", "A* path", "A"), ("q", "Q map", "Q"), ("trail", "Trail", "T")):
            self.toggle_buttons[what] = self.button(flow.next(self.button_width(label)), label, lambda x=what: self.toggle(x), tooltip=key)
        self.button(flow.next(self.button_width("Restart")), "Restart", lambda: self.choose_algo_restart(), tooltip="R")
        self.button(flow.next(self.button_width("Save run")), "Save run", self.save_run, tooltip="Ctrl+S", primary=True)
        self.button(flow.next(self.button_width("Replay")), "Replay", self.open_replay, tooltip="save and test the run")
        flow.newline()
        label_w = g.px(150)
        self.speed_label_pos = (flow.x, flow.y + bh // 2)
        flow.x += label_w
        self.speed_slider = self.add(UIHorizontalSlider(flow.next(g.px(220)), self.speed_index, (0, len(SPEEDS) - 1), g.manager, click_increment=1))
        flow.x += g.px(12)
        self.p_label_pos = (flow.x, flow.y + bh // 2)
        flow.x += g.px(80)
        self.p_slider = self.add(UIHorizontalSlider(flow.next(g.px(220)), self.run.guidance_p, (0.0, 1.0), g.manager, click_increment=0.05))
        if self.algo != "ddqna":
            self.p_slider.disable()
        flow.x += g.px(12)
        family_label_w = g.text.font(g.px(SIZE_BODY)).size("mazes")[0] + g.px(8)
        row = flow.next(family_label_w + min(g.px(300), max(g.px(160), w // 4)))
        self.family_label_pos = (row.x, row.centery)
        self.family_entry = self.add(UITextEntryLine(pygame.Rect(row.x + family_label_w, row.y, row.width - family_label_w, row.height),
                                                     g.manager, initial_text=self.family_text, placeholder_text=DEFAULT_FAMILY))
        if self.family:
            self.family_entry.disable()
        label = "One maze" if self.family else "Train on family"
        self.family_button = self.button(flow.next(self.button_width(label)), label, self.toggle_family,
                                         tooltip="back to the maze from the editor" if self.family else
                                         "a new maze from the family every episode (local observations)")
        top = flow.bottom + pad
        panel_w = min(g.px(400), int(w * 0.45))
        self.panel_rect = pygame.Rect(w - panel_w - pad, top, panel_w, h - top - pad)
        self.maze_rect = pygame.Rect(pad, top, self.panel_rect.x - 2 * pad, h - top - pad)
        self._heat = None
        self._update_toggle_buttons()

    def choose_algo_restart(self) -> None:
        """R: restart training with the same algorithm."""
        playing = self.playing
        self.restart(self.algo)
        self.playing = playing
        self.rebuild()
        self.game.notify(f"training restarted with {self.algo}")

    def _update_toggle_buttons(self) -> None:
        for what, button in getattr(self, "toggle_buttons", {}).items():
            button.select() if getattr(self, f"show_{what}") else button.unselect()

    @property
    def viewport(self) -> Viewport:
        """Where the grid is drawn."""
        return Viewport.fit(self.maze_rect, self.maze.rows, self.maze.cols)

    def handle_event(self, event, consumed: bool) -> None:
        """Widgets' events and the train keys."""
        if event.type == pygame_gui.UI_DROP_DOWN_MENU_CHANGED and event.ui_element is self.algo_menu:
            self.choose_algo(event.text)
        elif event.type == pygame_gui.UI_TEXT_ENTRY_CHANGED and event.ui_element is self.family_entry:
            self.family_text = event.text
        elif event.type == pygame_gui.UI_TEXT_ENTRY_FINISHED and event.ui_element is self.family_entry and not self.family:
            self.use_family(event.text)
        elif event.type == pygame_gui.UI_HORIZONTAL_SLIDER_MOVED:
            if event.ui_element is self.speed_slider:
                self.set_speed(int(round(event.value)))
            elif event.ui_element is self.p_slider:
                self.set_p(event.value)
        elif event.type == pygame.KEYDOWN:
            ctrl = event.mod & (pygame.KMOD_CTRL | pygame.KMOD_META)
            key = event.key
            if ctrl and key == pygame.K_s:
                self.save_run()
            elif ctrl:
                return
            elif key == pygame.K_SPACE:
                self.play_pause()
            elif key == pygame.K_n:
                self.single_step()
            elif key == pygame.K_e:
                self.finish_episode()
            elif key == pygame.K_a:
                self.toggle("astar")
            elif key == pygame.K_q:
                self.toggle("q")
            elif key == pygame.K_t:
                self.toggle("trail")
            elif key == pygame.K_r:
                self.choose_algo_restart()
            elif key in (pygame.K_PLUS, pygame.K_EQUALS, pygame.K_KP_PLUS, pygame.K_RIGHTBRACKET):
                self.set_speed(self.speed_index + 1)
            elif key in (pygame.K_MINUS, pygame.K_KP_MINUS, pygame.K_LEFTBRACKET):
                self.set_speed(self.speed_index - 1)

    # ------------------------------------------------------------------ drawing
    def draw(self, surface: pygame.Surface) -> None:
        """Maze, overlays, HUD, reward breakdown and plots."""
        g, r, env = self.game, self.game.renderer, self.run.env
        self.play_button.set_text("Pause" if (self.playing or self.to_episode_end) else "Play")
        vp = self.viewport
        if self.show_q and self.q_grid is not None and getattr(self, "_q_maze", None) is self.maze:
            key = (vp.cell, id(self.q_grid), id(self.maze))
            if self._heat is None or self._heat_key != key:
                # static layer + heatmap flattened into one opaque surface: one cheap blit a frame
                values, greedy = self.q_grid
                mask = ~self.maze.walls.copy()
                mask[self.maze.start] = mask[self.maze.goal] = False
                heat = r.base(self.maze.walls, self.maze.start, self.maze.goal, vp.cell).copy()
                heat.blit(r.heatmap_surface(vp.cell, values, greedy, mask), (0, 0))
                self._heat = heat.convert() if pygame.display.get_surface() is not None else heat
                self._heat_key = key
            surface.blit(self._heat, (vp.x, vp.y))
        else:
            r.draw_maze(surface, vp, self.maze.walls, self.maze.start, self.maze.goal)
        if self.show_astar:
            path = env.guidance.path(env.agent)
            if path and len(path) > 1:
                r.draw_path(surface, vp, path, ASTAR_PATH, max(2, vp.cell // 9), dots=False)
        if self.show_trail:
            r.draw_path(surface, vp, self.run.path, TRAIL, max(2, vp.cell // 7))
        r.draw_obstacles(surface, vp, env.obstacle_cells)
        last = self.last
        if last is not None:
            r.draw_arrow(surface, vp, last.cell_before, last.action, SOURCE_COLOURS[last.source])
        r.draw_agent(surface, vp, env.agent)
        self._draw_speed_labels(surface)
        self._draw_panel(surface)

    def _draw_speed_labels(self, surface: pygame.Surface) -> None:
        g = self.game
        speed = "max" if self.speed is None else f"{self.speed}/s"
        g.text.draw(surface, f"speed {speed}", self.speed_label_pos, g.px(SIZE_BODY), TEXT, anchor="midleft")
        p_colour = TEXT if self.algo == "ddqna" else TEXT_DIM
        g.text.draw(surface, f"p {self.run.guidance_p:.2f}", self.p_label_pos, g.px(SIZE_BODY), p_colour, anchor="midleft")
        g.text.draw(surface, "mazes", self.family_label_pos, g.px(SIZE_BODY), TEXT, anchor="midleft")

    def _draw_panel(self, surface: pygame.Surface) -> None:
        g = self.game
        rect = self.panel_rect
        draw_panel(surface, rect)
        x = rect.x + g.px(12)
        y = rect.y + g.px(8)
        head, body, small = g.px(SIZE_HEAD), g.px(SIZE_BODY), g.px(SIZE_SMALL)
        line = int(body * 1.4)
        state = self.run
        g.text.draw(surface, f"{self.algo} on {self.maze.name}", (x, y), head, ACCENT, bold=True)
        y += int(head * 1.45)
        if self.family:
            text = f"maze {state.maze_index + 1} of a family of {len(self.family)}, a new one each episode"
            g.text.draw(surface, text, (x, y), small, TEXT_DIM)
            y += int(small * 1.45)
        finished = "  (finished)" if self.trainer.finished else ""
        g.text.draw(surface, f"episode {state.episode + (0 if self.trainer.finished else 1)} / {self.config.episodes}{finished}", (x, y), body, TEXT, bold=True)
        g.text.draw(surface, f"step {state.env.steps}", (rect.right - g.px(12), y), body, TEXT, anchor="topright")
        y += line
        g.text.draw(surface, f"ε {state.epsilon:.3f}", (x, y), body, TEXT)
        g.text.draw(surface, f"{self.steps_per_second:,.0f} steps/s", (rect.right - g.px(12), y), body, TEXT, anchor="topright")
        y += line
        rate = f"{self.goal_rate[-1]:.0f}%" if self.goal_rate else "–"
        g.text.draw(surface, f"goal rate (last 100) {rate}", (x, y), body, TEXT)
        y += line
        if self.last_record is not None:
            rec = self.last_record
            colour = GOOD if rec["reason"] == "goal" else BAD
            g.text.draw(surface, f"last episode: {rec['reason']}, {rec['steps']} steps, reward {rec['reward']:+.0f}", (x, y), small, colour)
        y += int(line * 1.1)
        # last action and this episode's sources
        last = self.last
        if last is not None:
            text = f"last action {Action(last.action).name} by {SOURCE_LABELS[last.source]}"
            g.text.draw(surface, text, (x, y), body, SOURCE_COLOURS[last.source], bold=True)
        else:
            g.text.draw(surface, "press Space to train, N for one step", (x, y), body, TEXT_DIM)
        y += line
        cx = x
        for source in SOURCES:
            label = f"{SOURCE_LABELS[source]} {state.ep_sources[source]}"
            pygame.draw.rect(surface, SOURCE_COLOURS[source], (cx, y + small // 4, small, small), border_radius=3)
            r = g.text.draw(surface, label, (cx + small + g.px(5), y), small, TEXT)
            cx = r.right + g.px(14)
        y += int(line * 1.2)
        y = self._draw_reward_terms(surface, x, y, rect.right - g.px(12))
        # plots
        plot_top = y + g.px(6)
        space = rect.bottom - g.px(8) - plot_top
        if space > g.px(90):
            ph = min(g.px(130), (space - 2 * g.px(6)) // 3)
            now = time.perf_counter()
            for i, (key, series) in enumerate((("reward", self.rewards), ("goal", self.goal_rate), ("steps", self.steps))):
                prect = pygame.Rect(x, plot_top + i * (ph + g.px(6)), rect.width - g.px(24), ph)
                self.plots[key].draw(surface, prect, series, g.text, small, now)

    def _draw_reward_terms(self, surface: pygame.Surface, x: int, y: int, right: int) -> int:
        g = self.game
        body, small = g.px(SIZE_BODY), g.px(SIZE_SMALL)
        line = int(small * 1.45)
        last = self.last
        total = f"{last.reward:+.0f}" if last is not None else ""
        g.text.draw(surface, "reward of the last step", (x, y), body, TEXT, bold=True)
        g.text.draw(surface, total, (right, y), body, ACCENT, bold=True, anchor="topright")
        y += int(body * 1.45)
        terms = last.reward_terms if last is not None else {}
        shown = [(key, label) for key, label in TERM_LABELS if key in ("move", "closer", "near_obstacle", "revisit") or key in terms]
        for key, label in shown:
            value = terms.get(key)
            if key == "revisit" and value is not None:
                n = round(value / self.run.env.rewards.revisit) if self.run.env.rewards.revisit else 0
                label = f"revisit (−20 × {n})"
            if key == "collision" and last is not None and last.reason:
                label = f"collision ({last.reason})"
            colour = TEXT if value is not None else (90, 96, 112)
            g.text.draw(surface, label, (x + g.px(10), y), small, colour)
            g.text.draw(surface, "–" if value is None else f"{value:+.0f}", (right, y), small, colour, anchor="topright")
            y += line
        return y

    def help_lines(self) -> list[tuple[str, str]]:
        """Train keys."""
        return [
            ("Space", "play / pause training"),
            ("N", "one step"),
            ("E", "run to the end of the episode"),
            ("+ / −", "faster / slower (1 step/s … max)"),
            ("A", "A* path from the agent's cell"),
            ("Q", "Q-value heatmap and greedy arrows"),
            ("T", "the agent's trail this episode"),
            ("R", "restart training"),
            ("Ctrl+S", "save the run (like the train command)"),
            ("mazes + Enter", "train on a maze family: a new maze each episode (local observations)"),
        ]
