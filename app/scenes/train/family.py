"""Maze families for the train scene: a spec or a folder (within the app's size limit), the
measured recipe for unseen mazes, and the switch to a family after saying how long it takes here
(``TrainFamily``, a mixin of ``TrainScene``; what it needs of the scene is ``TrainFamilyHost``)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Callable, Protocol

import numpy as np

from agents.learning.config import AgentConfig
from agents.learning.presets import preset_settings
from agents.learning.trainer import Trainer
from app.scenes.train.controller import WINDOW, TrainController
from sim.families import parse_family
from sim.maze import Maze, MazeError

if TYPE_CHECKING:  # the game is handed to a scene; a scene never imports it
    from app.core.game import Game

#: The family spec the settings start with.
DEFAULT_FAMILY = "random:10x10:count=200:seed=0"
#: Most mazes the app generates or loads for a family (they are built before training starts;
#: the ``train --mazes`` command takes up to ``sim.families.MAX_FAMILY_SIZE``).
MAX_APP_FAMILY = 5000


#: Training on a family: the shipped seeing agent's recipe (``agents.learning.presets``;
#: docs/results/findings/seeing-agent.md). 2000 episodes, the one-maze default, leave a family agent near 9 %.
FAMILY_SETTINGS = {k: v for k, v in preset_settings("seeing").items() if k != "algo"}


def family_config(algo: str) -> AgentConfig:
    """``algo``'s settings for a maze family: the recipe's (the move mask among them)."""
    settings = dict(FAMILY_SETTINGS)
    if AgentConfig.for_algo(algo).reward != "shaped":
        settings.pop("progress_reward", None)  # a term of the shaped reward only
    return AgentConfig.for_algo(algo, **settings)


def load_family(spec: str) -> tuple[list[Maze], str]:
    """The mazes of ``spec`` and the spec to store (a folder made absolute); ``MazeError`` when bad or too big."""
    spec = spec.strip()
    if not spec:
        raise MazeError(f"give a maze family: a folder of maze files or a spec like {DEFAULT_FAMILY}")
    if spec.startswith("random:"):
        counts = [part.partition("=")[2] for part in spec.split(":")[2:] if part.startswith("count=")]
        if counts and counts[-1].isdigit() and int(counts[-1]) > MAX_APP_FAMILY:
            raise MazeError(
                f"{spec}: the app trains on at most {MAX_APP_FAMILY} mazes; use the train command with --mazes for more"
            )
    else:
        folder = Path(spec).expanduser()
        if folder.is_dir():
            if sum(1 for _ in zip(range(MAX_APP_FAMILY + 1), folder.glob("*.yaml"))) > MAX_APP_FAMILY:
                raise MazeError(
                    f"{spec}: the app trains on at most {MAX_APP_FAMILY} mazes; use the train command with --mazes for more"
                )
            spec = str(folder.resolve())
    return parse_family(spec), spec


#: Seconds of real training the time estimate measures (a throwaway trainer, nothing kept).
PROBE_SECONDS = 0.4


def estimate_seconds(config, family: list[Maze], seed: int, steps_per_episode: float | None) -> float:
    """How long ``config.episodes`` episodes on ``family`` take here: the speed measured by
    stepping a throwaway trainer with these settings for ``PROBE_SECONDS``, times the episodes,
    times ``steps_per_episode`` (the caller's best guess; the step limit when None)."""
    import time

    trainer = Trainer([family[0]], [config], [seed], families=[family])
    for _ in range(config.learning_starts):  # no gradient steps yet: not the speed of training
        trainer.step()
    steps, start = 0, time.perf_counter()
    while time.perf_counter() - start < PROBE_SECONDS:
        trainer.step()
        steps += 1
    per_step = (time.perf_counter() - start) / steps
    per_episode = config.max_steps if steps_per_episode is None else steps_per_episode
    return config.episodes * per_episode * per_step


def duration_text(seconds: float) -> str:
    """``seconds`` as a person says it: "about 6 h 10 min", "about 40 min", "under a minute"."""
    minutes = round(seconds / 60)
    if minutes < 1:
        return "under a minute"
    hours, minutes = divmod(minutes, 60)
    return f"about {hours} h {minutes} min" if hours else f"about {minutes} min"


class TrainFamilyHost(Protocol):
    """What ``TrainFamily`` needs of the scene it is mixed into (``TrainScene``; the app's host
    test checks that the scene has all of it and that the mixin uses nothing else)."""

    game: Game
    controller: TrainController
    #: the family spec in the settings (the one to switch to)
    family_text: str

    @property
    def algo(self) -> str: ...

    @property
    def family(self) -> list[Maze] | None: ...

    def guard(self, what: str, action: Callable[[], None]) -> None: ...

    def restart(self, algo: str | None = None, config: AgentConfig | None = None) -> None: ...


class TrainFamily:
    """The train scene's maze family: switch to it after saying how long it takes here, or back."""

    def use_family(self: TrainFamilyHost, spec: str | None) -> bool:
        """Train on the maze family ``spec`` (``None``: on the one maze again), after asking; a bad spec is shown."""
        c = self.controller
        if spec is None:

            def back_to_one_maze() -> None:
                c.family = c.family_spec = None
                self.restart(self.algo)

            self.guard("Change the mazes", back_to_one_maze)
            return True
        try:
            family, spec = load_family(spec)
        except MazeError as exc:
            self.game.show_message(str(exc), title="Cannot use this maze family")
            return False
        self._ask_family_length(family, spec)
        return True

    def _ask_family_length(self: TrainFamilyHost, family: list[Maze], spec: str) -> None:
        """The family's recipe takes hours: say how many here (measured), and offer a tenth of it."""
        c, config = self.controller, family_config(self.algo)
        per_episode = float(np.mean(c.steps[-WINDOW:])) if c.steps else None
        seconds = estimate_seconds(config, family, c.seed, per_episode)
        shorter = max(1, config.episodes // 10)
        guess = (
            f"episodes as long as this run's so far ({per_episode:.0f} steps)"
            if per_episode is not None
            else f"every episode at the step limit ({config.max_steps} steps)"
        )

        def switch(episodes: int) -> None:
            c.family, c.family_spec, self.family_text = family, spec, spec
            self.restart(config=config.replace(episodes=episodes))
            self.game.notify(
                f"{episodes:,} episodes on {len(family)} mazes (local view {config.local_view}); "
                f"{config.episodes:,} is the seeing agent's recipe for unseen mazes",
                seconds=8,
            )

        self.game.ask(
            f"Training on the family ({len(family)} mazes, a new one each episode) follows the seeing "
            f"agent's recipe: {config.episodes:,} episodes with a bigger network, {duration_text(seconds)} on this "
            f"computer (its speed measured just now, {guess}). A tenth of it shows the idea sooner.",
            [
                (
                    f"Train {config.episodes:,} episodes",
                    lambda: self.guard("Change the mazes", lambda: switch(config.episodes)),
                ),
                (
                    f"Train {shorter:,} ({duration_text(seconds * shorter / config.episodes)})",
                    lambda: self.guard("Change the mazes", lambda: switch(shorter)),
                ),
                ("Cancel", None),
            ],
            title="Train on the family",
        )

    def toggle_family(self: TrainFamilyHost) -> None:
        """Train on the family in the settings, or back on the one maze."""
        self.use_family(None if self.family else self.family_text)
