"""``TrainController``: the state of a training in the app, without pygame.

It owns the ``Trainer`` (the same ``Trainer.step()`` as the ``train`` command), the stepping
budget and speed, the series the panel plots, the periodic greedy evaluation (the ``train``
command's evaluation hook, ``agents.runs.hooks``), whether the run is saved, and writing the
run folder. The scene only turns events into calls and draws what this holds, so everything
here is tested without a window.
"""

from __future__ import annotations

import time
from collections import deque
from pathlib import Path

import numpy as np

from agents.errors import AgentError
from agents.learning.algorithms import is_dqn, label, names
from agents.learning.carry import Carry
from agents.learning.config import EVAL_EPISODES, EVAL_EVERY, AgentConfig
from agents.learning.diagnosis import Diagnosis, diagnose, greedy_walk, needs_explaining
from agents.learning.presets import app_default
from agents.learning.trainer import SOURCES, StepResult, Trainer
from agents.runs.folder import (
    check_network_fits,
    load_run,
    load_run_carry,
    read_run_yaml,
    run_fingerprint,
    run_name,
    write_run,
)
from agents.runs.hooks import CheckpointHook, EvaluationHook, end_of_step, evaluator_for
from agents.runs.shipped import start_of
from sim.maze import Maze

#: Speed settings in env steps per second; ``None`` is "as fast as the frame budget allows".
SPEEDS = (1, 2, 5, 10, 30, 60, 120, 300, 1000, None)
#: Share of a 60 Hz frame spent stepping at the fastest speed.
STEP_BUDGET_S = 0.6 / 60.0
#: When drawing a frame takes longer than usual (a slow or busy machine), stepping still gets
#: 60 % of the frame (1.5 x the rest of it), up to this many seconds.
MAX_STEP_BUDGET_S = 0.020
#: At max speed the screen is drawn at most this many times a second and the training runs flat
#: out in between, so it trains nearly as fast as the ``train`` command (``bench --only gui``).
MAX_SPEED_FPS = 30
#: ... and never less than this share of the time, however long a frame takes to draw (a busy
#: machine, a large maze with the Q map on): the frame rate drops instead (0.85 measured 82 to 88 %
#: of the headless rate, 0.9 86 % over longer blocks: ``bench --only gui``).
MAX_SPEED_SHARE = 0.9
#: ... but the window still answers a click or a key within this many seconds.
MAX_SPEED_BUDGET_S = 0.5
#: Episodes the training goal rate and the reward mean are taken over (panel and plot headers alike).
WINDOW = 100
#: Greedy evaluation steps taken per call while the evaluation runs beside training.
EVAL_SLICE = 25
#: Episodes a watched pre-trained agent runs before it pauses (then it runs on this many more).
WATCH_EPISODES = 100
#: A watched agent never updates: the replay memory only has to hold what it stores, not a training's worth.
WATCH_REPLAY = 1000


def speed_index(speed: int | None) -> int:
    """The index in ``SPEEDS`` of ``speed`` steps a second (None: the fastest), or of the nearest one."""
    if speed is None:
        return len(SPEEDS) - 1
    return min(range(len(SPEEDS) - 1), key=lambda i: (abs(SPEEDS[i] - speed), i))


class TrainController:
    """One live training: trainer, speed, plotted series, evaluation, saving."""

    def __init__(
        self,
        maze: Maze,
        algo: str = "ddqna",
        seed: int = 0,
        *,
        config: AgentConfig | None = None,
        trainer: Trainer | None = None,
        family: list[Maze] | None = None,
        family_spec: str | None = None,
        eval_every: int = EVAL_EVERY,
        eval_episodes: int = EVAL_EPISODES,
    ):
        """``config`` and ``trainer`` continue a training (a restored autosave); ``family`` trains on a
        new maze of it every episode, ``maze`` being the first; ``eval_every`` 0 turns evaluation off."""
        maze.validate(source=maze.name)
        self.base_maze = maze
        self.family = family
        self.family_spec = family_spec if family else None
        self.seed = int(seed)
        self.eval_every = int(eval_every)
        self.eval_episodes = int(eval_episodes)
        self.playing = False
        self.to_episode_end = False
        self.speed_index = 3
        self.accumulator = 0.0
        self.train_seconds = 0.0
        self.saved_dir: Path | None = None
        self._saved_steps = 0
        self._other_s = 0.0
        self._update_end: float | None = None
        #: True for a pre-trained agent that only acts (``watch``): nothing learns, nothing to save.
        self.watching = False
        self.restart(config.algo if config else algo, config=config, trainer=trainer)

    # ------------------------------------------------------------------ the run
    def restart(
        self, algo: str | None = None, config: AgentConfig | None = None, trainer: Trainer | None = None
    ) -> None:
        """A fresh trainer with ``config`` (or ``algo``'s defaults), or ``trainer`` to continue."""
        if config is None:  # a family needs the maze-independent observation
            algo = algo or self.algo
            config = AgentConfig.for_algo(algo, obs="local") if self.family else app_default(algo)
        self.config = config
        self.algo = config.algo
        start_dir = None
        if trainer is None:
            if self.family:
                trainer = Trainer([self.family[0]], [config], [self.seed], families=[self.family])
            else:
                start_dir = start_of(config)
                trainer = preset_trainer(self.base_maze, config, self.seed, start_dir)
        self.trainer = trainer
        self.last: StepResult | None = None
        self.last_record: dict | None = None
        self.rewards: list[float] = []
        self.steps: list[int] = []
        self.goal_rate: list[float] = []
        self._recent_goals: deque[bool] = deque(maxlen=WINDOW)
        self._recent_rewards: deque[float] = deque(maxlen=WINDOW)
        #: Actions by source over the whole run (the trainer's own counters restart every episode).
        self.sources_total = {s: 0 for s in SOURCES}
        for record in self.run.history:  # a continued training shows its past episodes
            self._record(record)
            steps = int(record["steps"])
            self.sources_total["astar"] += round(float(record.get("astar_share") or 0.0) * steps)
        self.evaluator = evaluator_for(
            self.first_maze, config, self.seed, self.eval_every, self.eval_episodes, self.family
        )
        #: what runs beside training, the ``train`` command's hooks (``agents.runs.hooks``)
        self.hooks = [EvaluationHook({0: self.evaluator}, background=True)] if self.evaluator else []
        self.saved_dir = None
        self._saved_steps = 0
        self.accumulator = 0.0
        self.to_episode_end = False
        self.q_grid = None
        self._diagnosed: tuple[int, Diagnosis | None] = (0, None)
        if start_dir is not None and self.evaluator is not None:
            # the greedy test curve's first point: the agent as it starts, before this maze
            self.evaluator.start(self.trainer.weights(0), 0)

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

    @property
    def finished(self) -> bool:
        """True when the run has done all its episodes."""
        return self.trainer.finished

    @property
    def still_learning(self) -> bool:
        """False while the run still has episodes to train (the panel's "now learning this maze")."""
        return not self.finished

    @property
    def episodes_done(self) -> int:
        """Finished training episodes."""
        return self.run.episode

    @property
    def eval_rows(self) -> list[dict]:
        """The periodic evaluations so far (``eval.csv`` rows)."""
        return self.evaluator.rows if self.evaluator else []

    def restore_evaluation(self, rows: list[dict] | None) -> None:
        """The periodic tests of a restored autosave (its ``eval.csv``), kept up to the episode
        the training stopped at, so the panel and the plot show the test history again."""
        if self.evaluator is not None and rows:
            self.evaluator.rows = [dict(r) for r in rows if 0 <= int(r["episode"]) <= self.episodes_done]

    def worth_saving(self) -> bool:
        """True when the unsaved training has at least one finished episode (a run of 0 episodes
        holds nothing a saved run could show, so quitting does not offer to save it)."""
        return self.unsaved() and self.episodes_done > 0

    def unsaved(self) -> bool:
        """True when the run has trained since it was last saved (or was never saved); never
        for a watched agent, which learns nothing."""
        return not self.watching and self.run.env_steps > 0 and self.run.env_steps != self._saved_steps

    def describe(self) -> str:
        """'DDQNA classroom on env-01, 340 episodes' for questions and messages."""
        from app.ui.wording import count, run_title

        where = f"a family of {len(self.family)} mazes" if self.family else self.first_maze.name
        return f"{run_title(self.config, short=True)} on {where}, {count(self.episodes_done, 'episode')}"

    def extend(self, episodes: int) -> None:
        """Train ``episodes`` more (a finished run trains on, same network, replay and ε)."""
        self.trainer.extend(0, episodes)
        self.config = self.run.config

    # ------------------------------------------------------------------ stepping
    @property
    def speed(self) -> int | None:
        """Steps per second (``None``: as fast as possible)."""
        return SPEEDS[self.speed_index]

    def set_speed(self, index: int) -> None:
        """Choose a speed from ``SPEEDS``."""
        self.speed_index = int(min(max(index, 0), len(SPEEDS) - 1))
        self.accumulator = 0.0

    def set_p(self, p: float) -> None:
        """The A* probability p, from the next step on."""
        self.trainer.set_guidance_p(0, round(float(min(max(p, 0.0), 1.0)), 2))

    def play_pause(self) -> bool:
        """Space: play or pause; False (and paused) when the run has finished."""
        self.to_episode_end = False
        self.playing = not self.playing and not self.finished
        return not self.finished

    def single_step(self) -> bool:
        """N: one step, paused; False when the run has finished."""
        self.playing = self.to_episode_end = False
        return self.step_once()

    def finish_episode(self) -> bool:
        """E: run to the end of this episode, then pause; False when the run has finished."""
        if self.finished:
            return False
        self.playing = False
        self.to_episode_end = True
        return True

    def step_once(self) -> bool:
        """One ``Trainer.step()``; False when training has finished."""
        if self.finished:
            self.playing = self.to_episode_end = False
            return False
        start = time.perf_counter()
        results = self.trainer.step()
        self.train_seconds += time.perf_counter() - start
        if not results:
            return False
        result = results[0]
        self.last = result
        self.sources_total[result.source] += 1
        if result.episode_done:
            self._record(result.record)
        # a hook that asks to stop pauses, as E does at the end of the episode
        if end_of_step(self.hooks, self.trainer, results) or (result.episode_done and self.to_episode_end):
            self.to_episode_end = self.playing = False
        if self.finished:
            self.playing = False
        return True

    def _record(self, record: dict) -> None:
        self.last_record = record
        self.rewards.append(float(record["reward"]))
        self.steps.append(int(record["steps"]))
        self._recent_goals.append(record["reason"] == "goal")
        self._recent_rewards.append(float(record["reward"]))
        self.goal_rate.append(100.0 * sum(self._recent_goals) / len(self._recent_goals))

    @property
    def reward_mean(self) -> float | None:
        """Mean reward of the last ``WINDOW`` episodes (what the panel and the plot header show)."""
        return float(np.mean(self._recent_rewards)) if self._recent_rewards else None

    def update(self, dt: float, now: float | None = None) -> None:
        """Step for one frame: an accumulator at a set speed, a time budget at full speed; then
        advance a pending evaluation within what is left of the budget."""
        now = time.perf_counter() if now is None else now
        if self._update_end is not None:  # the rest of the last frame: drawing, UI, events
            self._other_s = 0.8 * self._other_s + 0.2 * min(now - self._update_end, 0.1)
        if self.playing and self.speed is None and not self.to_episode_end:
            budget = max(
                1.0 / MAX_SPEED_FPS - self._other_s, self._other_s * MAX_SPEED_SHARE / (1 - MAX_SPEED_SHARE)
            )
            budget = min(budget, MAX_SPEED_BUDGET_S)
        else:
            budget = min(max(STEP_BUDGET_S, 1.5 * self._other_s), MAX_STEP_BUDGET_S)
        deadline = now + budget
        if self.to_episode_end or (self.playing and self.speed is None):
            while (
                self.step_once() and (self.to_episode_end or self.playing) and time.perf_counter() < deadline
            ):
                pass
        elif self.playing:
            interval = 1.0 / self.speed
            self.accumulator += dt
            while self.accumulator >= interval and time.perf_counter() < deadline:
                self.accumulator -= interval
                if not self.step_once():
                    break
            self.accumulator = min(
                self.accumulator, interval
            )  # a backlog the budget could not pay is dropped
        evaluator = self.evaluator
        while evaluator is not None and evaluator.running:
            evaluator.advance(EVAL_SLICE)
            if time.perf_counter() >= deadline + budget / 2:
                break
        self._update_end = time.perf_counter()

    def finish_evaluation(self) -> None:
        """Run a pending evaluation to its end (tests; before saving)."""
        while self.evaluator is not None and self.evaluator.running:
            self.evaluator.advance(10_000)

    # ------------------------------------------------------------------ why the test fails
    def diagnosis(self) -> Diagnosis | None:
        """Why the last greedy test failed (``agents.learning.diagnosis``): what its episodes ran
        into, or the network's greedy walk on the static maze; None while the test does not fail,
        and for a maze family, whose maze changes every episode. Worked out once per test."""
        rows = self.eval_rows
        if not rows or self.family:
            return None
        if self._diagnosed[0] != len(rows):
            row, found = rows[-1], None
            episode = int(row["episode"])
            training = self.goal_rate[episode - 1] if 0 < episode <= len(self.goal_rate) else None
            if needs_explaining(training, 100.0 * float(row["goal_rate"]), episode, WINDOW):
                _, greedy, _ = self._q_arrays()
                maze = self.maze
                walk = greedy_walk(maze.walls, maze.start, maze.goal, greedy)
                found = diagnose(walk, row.get("endings"))
            self._diagnosed = (len(rows), found)
        return self._diagnosed[1]

    # ------------------------------------------------------------------ Q values
    def q_table(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(max Q per cell, greedy action per cell, all eight Q values per cell); NaN on walls."""
        self.q_grid = self._q_arrays()
        self.q_maze = self.maze
        return self.q_grid

    def _q_arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        maze, env = self.maze, self.run.env
        free = np.argwhere(~maze.walls)
        obs = np.stack([env.observation_at((int(r), int(c))) for r, c in free])
        q = self.trainer.q_values(0, obs)
        if getattr(
            self.config, "action_mask", False
        ):  # show the move the masked agent would take, not a blocked one
            masks = np.stack([env.action_mask((int(r), int(c))) for r, c in free]).astype(bool)
            q = np.where(masks | ~masks.any(1, keepdims=True), q, -np.inf)
        values = np.full(maze.shape, np.nan)
        greedy = np.zeros(maze.shape, dtype=np.int64)
        every = np.full((*maze.shape, q.shape[1]), np.nan)
        values[free[:, 0], free[:, 1]] = q.max(1)  # a masked row keeps at least one finite value
        greedy[free[:, 0], free[:, 1]] = q.argmax(1)
        every[free[:, 0], free[:, 1]] = q
        return values, greedy, every

    # ------------------------------------------------------------------ saving
    def walls(self) -> list[float]:
        """The run's training seconds so far (a checkpoint's clock, ``TrainingClock``)."""
        return [self.train_seconds]

    def checkpoint_hook(self, folder: Path) -> CheckpointHook:
        """The autosave's checkpoint in ``folder``, as the ``train`` command's: with the run's
        fingerprint and seconds, so a resume checks it against ``run.yaml``."""
        fingerprint = run_fingerprint(self.first_maze, self.config, self.seed, self.family_spec)
        return CheckpointHook(folder, 0, [fingerprint], self)

    def train_stats(self) -> dict:
        """``train.json``'s timing figures."""
        state, wall = self.run, self.train_seconds
        return {
            "env_steps": state.env_steps,
            "updates": state.updates,
            "wall_seconds": wall,
            "steps_per_second": state.env_steps / wall if wall > 0 else 0.0,
        }

    def save_run(self, runs_dir: Path) -> Path:
        """Write the run folder like the ``train`` command (``OSError``/``AgentError`` propagate)."""
        self.finish_evaluation()  # a test running beside training: its point belongs in eval.csv
        state = self.run
        label = "family" if self.family else self.first_maze.name
        out = Path(runs_dir) / run_name(label, self.algo, self.seed)
        n = 1
        while out.exists():
            n += 1
            out = Path(runs_dir) / f"{run_name(label, self.algo, self.seed)}-{n}"
        config = (
            self.config.replace(guidance_p=state.guidance_p)
            if state.guidance_p != self.config.guidance_p
            else self.config
        )
        write_run(
            out,
            maze=self.first_maze,
            config=config,
            seed=self.seed,
            weights=self.trainer.weights(0),
            history=list(state.history),
            train_stats=self.train_stats(),
            family=self.family_spec,
            evaluation=list(self.eval_rows) or None,
            started_from=state.started_from,
        )
        self.saved_dir = out
        self._saved_steps = state.env_steps
        return out

    # ------------------------------------------------------------------ after a saved run
    def start_after(self, folder: Path) -> None:
        """Train this maze after the saved run in ``folder``, as the paper trains one maze after
        another (Section 4.1): the run's settings and the weights it saved (and its target, Adam
        state and replay when it kept a ``carry.pt``), ε and p from their start, this training's
        episode count. ``AgentError`` in one line for a run the app cannot continue (not a DQN
        run, a maze family, a network that does not fit this maze); the training on screen is
        then left as it was."""
        if self.family:
            raise AgentError("a maze family trains from scratch; train one maze to start after a saved run")
        config, trainer = _after_run(self.base_maze, Path(folder), self.config.episodes, self.seed)
        self.restart(config=config, trainer=trainer)

    @classmethod
    def after(cls, maze: Maze, folder: Path, episodes: int, seed: int = 0) -> "TrainController":
        """A new controller training ``maze`` for ``episodes`` after the saved run in ``folder``
        (as ``start_after``, without building a fresh agent first only to replace it)."""
        config, trainer = _after_run(maze, Path(folder), episodes, seed)
        return cls(maze, seed=seed, config=config, trainer=trainer)

    @classmethod
    def watch(
        cls, maze: Maze, folder: Path, episodes: int = WATCH_EPISODES, seed: int = 0
    ) -> "TrainController":
        """A controller that runs the saved agent in ``folder`` on ``maze`` without training it:
        its weights, ε 0, A* p 0 and no gradient update ever (``learning_starts`` at its most),
        no periodic test (every episode already is one); ``watching`` is set. ``AgentError`` in
        one line for a folder that is no DQN-family run or whose network cannot drive ``maze``."""
        maze.validate(source=maze.name)
        folder = Path(folder)
        run = load_run(folder)
        _require_dqn_run(folder, run.algo)
        check_network_fits(run, maze)
        config = run.config.replace(
            episodes=int(episodes),
            epsilon_start=0.0,
            epsilon_end=0.0,
            guidance_p=0.0,
            guidance_decay=1.0,
            learning_starts=10**9,
            replay_size=WATCH_REPLAY,
        )
        # the weights alone: a carry.pt's target, Adam state and replay serve only a training
        start = Carry.from_weights(folder.name, run.weights)
        trainer = Trainer([maze], [config], [seed], starts=[start])
        controller = cls(maze, seed=seed, config=config, trainer=trainer, eval_every=0)
        controller.watching = True
        return controller


def _after_run(maze: Maze, folder: Path, episodes: int, seed: int) -> tuple[AgentConfig, Trainer]:
    """The settings and the trainer of a training of ``maze`` after the run in ``folder``."""
    maze.validate(source=maze.name)
    config, _maze, _seed = read_run_yaml(folder)
    _require_dqn_run(folder, config.algo)
    config = config.replace(episodes=episodes)
    return config, Trainer([maze], [config], [seed], starts=[load_run_carry(folder)])


def preset_trainer(maze: Maze, config: AgentConfig, seed: int, start_dir: Path | None) -> Trainer:
    """The trainer of a new run on ``maze``: from the shipped agent in ``start_dir`` (a preset
    that starts from one, ``agents.learning.presets.PRESET_STARTS``), else from scratch."""
    if start_dir is None:
        return Trainer.single(maze, config, seed)
    run = load_run(start_dir)
    check_network_fits(run, maze)
    return Trainer([maze], [config], [seed], starts=[Carry.from_weights(str(start_dir), run.weights)])


def _require_dqn_run(folder: Path, algo: str) -> None:
    """``AgentError`` in one line when the run in ``folder`` is no DQN-family run (the app's
    trainer steps the DQN family; PPO and A2C runs are SB3's)."""
    if not is_dqn(algo):
        dqn = [label(a) for a in names("dqn")]
        raise AgentError(
            f"{folder.name}: is a {algo} run; the app runs {', '.join(dqn[:-1])} and {dqn[-1]} agents"
        )
