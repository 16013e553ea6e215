"""No program words on the screen a class looks at: the train and replay views after episodes
that end in every way say "hit an obstacle" and "step limit", never the env's ``dynamic`` or
``max_steps``, the algorithm ids (``ddqn-star``) or a zero-based cell (``[6, 1]``); driven by
posted events under SDL's dummy driver."""

from __future__ import annotations

import re

import pygame
from test_app_class_success import MARKED, panel_texts
from test_app_scenes import game, open_scene, press  # noqa: F401  (the game fixture)

from agents.learning.config import AgentConfig

SMALL = {"hidden": 16, "batch_size": 8, "learning_starts": 16}
#: what the screen must not show: the env's end reasons, algorithm ids, a zero-based cell
PROGRAM_WORDS = re.compile(r"\bdynamic\b|max_steps|ddqn-star|ddqn_star|\[\d+, \d+\]")


def screen_words(game, scene, panel) -> str:
    """Everything the scene's ``panel`` draws, scrolled through, and the frame's other texts."""
    scene.show_details = True
    return panel_texts(game, panel)


def test_the_train_and_replay_views_speak_plain_words(game):
    from app.scenes.replay import ReplayScene
    from app.scenes.train import TrainScene

    seen = {}
    for algo in ("ddqna", "ddqn-star"):
        config = AgentConfig.for_algo(algo, episodes=12, max_steps=12, **SMALL)
        train = open_scene(game, TrainScene(game, MARKED, config=config))
        while not train.controller.finished:
            train.step_once()
        reasons = {row["reason"] for row in train.controller.run.history}
        assert "max_steps" in reasons  # the episodes did end at the step limit
        press(game, pygame.K_d)
        seen[f"train {algo}"] = screen_words(game, train, train.panel.text)
        out = train.save_run()
        replay = open_scene(game, ReplayScene(game, out))
        game.run_frames(30)
        # the run folder's own name is a file name, shown as it is on disk
        seen[f"replay {algo}"] = screen_words(game, replay, replay.panel).replace(out.name, "<folder>")
    for view, text in seen.items():
        assert text.strip(), view
        assert not PROGRAM_WORDS.search(text), (
            view,
            [text[max(0, m.start() - 60) : m.end() + 20] for m in PROGRAM_WORDS.finditer(text)],
        )
    assert "step limit" in seen["train ddqna"]
    assert "DDQN*" in seen["train ddqn-star"]


def test_the_reward_is_explained_as_this_run_earns_it():
    """The panel's sentence on the reward follows the run's settings: the classroom agent's
    progress term and no obstacle term, the paper's Eq. 1, the standard reward's −1 a step."""
    from agents.learning.config import AgentConfig
    from agents.learning.presets import preset_config
    from app.ui.wording import reward_explained

    classroom = reward_explained(preset_config("classroom"))
    assert "distance gained towards the goal" in classroom and "nearer an obstacle" not in classroom
    paper = reward_explained(preset_config("paper"))
    assert "−5 a step, +10 closer to the goal, −20 nearer an obstacle" in paper
    assert "−20 × n for a cell visited n times" in paper and "goal +100, collision −100" in paper
    standard = reward_explained(AgentConfig.for_algo("ddqn", max_steps=300))
    assert standard.startswith("Each step earns −1;") and "loops for 300 steps" in standard
