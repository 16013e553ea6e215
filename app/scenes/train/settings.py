"""The train scene's Settings… window and the one-click fix (``TrainSettings``, a mixin of
``TrainScene``; what it needs of the scene is ``TrainSettingsHost``).

Settings… has two pages, every setting a teacher changes with its default; "Train with these
settings" applies both pages after asking. The form shows p as the slider set it, so the
slider and Settings never disagree. When the greedy test fails, ``fix_offer`` names the one
change that addresses what the network alone does (``agents.learning.diagnosis``)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Callable, Protocol

from agents.errors import AgentError
from agents.learning.config import AgentConfig
from agents.learning.diagnosis import Diagnosis
from agents.learning.presets import PRESETS, app_default, preset_config, preset_settings
from agents.learning.trainer import RunState
from app.scenes.train.controller import TrainController
from app.scenes.train.family import DEFAULT_FAMILY, family_config
from app.ui.forms import Field, FormWindow
from app.ui.wording import SEEING_FIX, SETTING_LABELS, setting_text
from sim.env import BLOCKED_MOVES
from sim.maze import Maze

if TYPE_CHECKING:  # the game is handed to a scene; a scene never imports it
    from app.core.game import Game

#: Episodes "Train N more" adds by default.
MORE_EPISODES = 500
#: The settings a teacher changes, in the order the settings window shows them: (key, label).
TEACHER_SETTINGS = tuple(
    (key, SETTING_LABELS[key])
    for key in (
        "episodes",
        "epsilon_decay",
        "guidance_p",
        "gamma",
        "learning_rate",
        "blocked_move",
        "action_mask",
    )
)
#: The settings window's first page (the learning itself); the move rules go on the second.
FIRST_PAGE = ("episodes", "epsilon_decay", "guidance_p", "gamma", "learning_rate")
CHOICES = {"blocked_move": BLOCKED_MOVES, "action_mask": ("false", "true")}


def teacher_settings() -> list[tuple[str, str]]:
    """The ``TEACHER_SETTINGS`` (key, label) pairs."""
    return list(TEACHER_SETTINGS)


class TrainSettingsHost(Protocol):
    """What ``TrainSettings`` needs of the scene it is mixed into (``TrainScene``; the app's host
    test checks that the scene has all of it and that the mixin uses nothing else)."""

    game: Game
    controller: TrainController
    #: the family spec in the settings, what "Train N more" adds, the other page's edits
    family_text: str
    more_episodes: int
    settings_draft: dict[str, str]
    #: what the fix button does (set where the panel places it)
    fix_action: Callable[[], None] | None

    @property
    def algo(self) -> str: ...

    @property
    def config(self) -> AgentConfig: ...

    @property
    def run(self) -> RunState: ...

    @property
    def family(self) -> list[Maze] | None: ...

    @property
    def more_label(self) -> str: ...

    def guard(self, what: str, action: Callable[[], None]) -> None: ...

    def restart(self, algo: str | None = None, config: AgentConfig | None = None) -> None: ...

    def toggle_family(self) -> None: ...

    def train_more(self) -> None: ...


class TrainSettings:
    """``open_settings`` and the form's actions."""

    def apply_fix(self: TrainSettingsHost) -> None:
        """The fix button: what ``fix_offer`` offered when the panel last placed it."""
        if self.fix_action is not None:
            self.fix_action()

    def fix_offer(self: TrainSettingsHost, found: Diagnosis) -> tuple[str, Callable[[], None]] | None:
        """The one-click fix for what the network alone does (``found``): the agent that sees
        (the classroom preset) for a network that cannot see the obstacle it runs into; the
        classroom settings for a blocked move or a loop when the run lacks them, else the move
        mask for a blocked move; else training on."""
        classroom = {k: v for k, v in preset_settings("classroom").items() if k != "algo"}
        missing = {k: v for k, v in classroom.items() if getattr(self.config, k) != v}
        if found.kind == "obstacle" and self.config.obs != "local":
            label, config = SEEING_FIX, preset_config("classroom")
        elif found.kind in ("blocked", "loop") and missing:
            label, config = "Train with the classroom setting", self.config.replace(**missing)
        elif found.kind == "blocked" and not self.config.action_mask:
            label, config = "Train with the move mask", self.config.replace(action_mask=True)
        elif self.controller.finished:
            return self.more_label, self.train_more
        else:
            return None
        return label, lambda: self.guard(label, lambda: self.restart(config=config))

    @property
    def live_config(self: TrainSettingsHost) -> AgentConfig:
        """The run's settings as they are now: p as the slider set it (one place for p)."""
        p = self.run.guidance_p
        return self.config if p == self.config.guidance_p else self.config.replace(guidance_p=p)

    def open_settings(self: TrainSettingsHost, page: str = "agent") -> None:
        """The settings window, two pages: the agent's settings with their defaults, and the tests and
        mazes; "Train with these settings" applies both pages."""
        c = self.controller
        config = self.live_config
        defaults = settings_defaults(config, self.algo, bool(self.family))
        values = {key: setting_text(getattr(config, key)) for key, _ in teacher_settings()}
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
            Field(
                key,
                f"{label} (default {setting_text(getattr(defaults, key))})",
                values[key],
                CHOICES.get(key),
            )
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

    def _switch_page(self: TrainSettingsHost, values: dict[str, str], page: str) -> None:
        self.settings_draft.update(values)
        self.open_settings(page)

    def _drop_draft(self: TrainSettingsHost, values: dict[str, str]) -> None:
        self.settings_draft = {}

    def _family_from_form(self: TrainSettingsHost, values: dict[str, str]) -> None:
        self.family_text = values.get("family", self.family_text).strip() or DEFAULT_FAMILY
        self.toggle_family()

    def settings_from(self: TrainSettingsHost, values: dict[str, str]) -> tuple[AgentConfig, int, int, int]:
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

    def apply_settings(self: TrainSettingsHost, values: dict[str, str]):
        """Train: check the settings, then (after asking) a new run with them; a bad value keeps the window open."""
        c, config = self.controller, self.live_config
        values = (
            {
                key: str(getattr(config, key)).lower()
                if isinstance(getattr(config, key), bool)
                else str(getattr(config, key))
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


def settings_defaults(config: AgentConfig, algo: str, family: bool) -> AgentConfig:
    """What the settings window calls each setting's default: the value of the preset the run
    was started from (the classroom agent's 200 episodes, the paper's 2000), whatever the window
    or the p slider changed since, else the value the app starts ``algo`` with (on a maze
    family, the family's); a student who edited a value sees what to type to get it back."""
    edited = {key for key, _ in teacher_settings()} | {"guidance_p", "episodes"}

    def kept(c: AgentConfig) -> dict:
        return {k: v for k, v in c.to_dict().items() if k not in edited}

    for name in PRESETS:
        preset = preset_config(name)
        if kept(preset) == kept(config):
            return preset
    return family_config(algo) if family else app_default(algo)
