"""Named settings: ``paper`` (the paper's DDQNA), ``classroom`` (the app's default, beyond the
paper) and, for a maze family, ``seeing`` (the shipped seeing agent's recipe).

This is the one place that says what ``classroom`` is: its settings and the shipped agent its
run starts from (``PRESET_STARTS``). The app's train view starts from it, and
``python main.py train MAZE --preset classroom`` reaches the same run; ``--preset paper``
gives the paper's DDQNA (Table 5, the ``position`` observation). A preset is a mapping of
``AgentConfig`` fields laid under everything else: a ``--config`` file, ``--set`` and the flags
all win over it.
"""

from __future__ import annotations

import functools
from typing import Any

from agents.errors import AgentError
from agents.learning.config import AgentConfig

#: The settings each preset lays under the run's own; ``paper`` is DDQNA with every default.
PRESETS: dict[str, dict[str, Any]] = {
    "paper": {"algo": "ddqna"},
    # filled in below from the seeing recipe: the classroom agent is the shipped seeing agent
    # trained on the one maze (``PRESET_STARTS``)
    "classroom": {},
}
#: Presets for a maze family (a new maze each episode), not one maze: the app's family training
#: and ``make seeing-agent`` use ``seeing``. Beyond the paper: the maze-independent observation
#: (goal direction and distance, 9 x 9 windows of walls, obstacles and visits), a wider network,
#: the move mask (also ruling out moves into an obstacle's reach), guidance by ``astar-replan``,
#: a lower learning rate, a visit window that counts to 20 visits, the potential-based closer term,
#: and six times the paper's episodes; the paper's constant p
#: (fading it cost 24 points under ``blocked_move: stay``: docs/results/findings/seeing-agent.md).
FAMILY_PRESETS: dict[str, dict[str, Any]] = {
    "seeing": {
        "algo": "ddqna",
        "obs": "local",
        "episodes": 12_000,
        "hidden": 128,
        "local_view": 9,
        "action_mask": True,
        "progress_reward": True,
        # no move onto an obstacle or into a cell it may enter next: 93.0 % against 90.0 % on the
        # unseen 10x10 mazes (3 seeds each), and higher on 15x15 and 20x20 (docs/results/findings/seeing-agent.md)
        "mask_obstacles": True,
        # the guided move from astar-replan, around the obstacles, not the static A* that walks
        # into them, and Adam at 1e-3: 94.2 / 93.0 / 96.6 % on unseen 10x10 / 15x15 / 20x20 mazes
        # against 93.0 / 88.5 / 95.2 with neither (3 seeds each; each alone: docs/results/findings/seeing-agent.md)
        "guidance_planner": "replan",
        "learning_rate": 1e-3,
        # the visit window counts to 20 visits, not 3, so a cell the agent keeps coming back to
        # keeps changing how it looks: 96.8 / 95.2 / 97.7 % on unseen 10x10 / 15x15 / 20x20 mazes
        # against 94.2 / 93.0 / 96.6 (3 seeds each; docs/results/findings/seeing-agent.md)
        "visit_cap": 20,
    },
}
# Beyond the paper, the app's default: the shipped seeing agent (the ``seeing`` recipe, trained on
# 5000 random 10x10 mazes) trained on the one maze for 200 episodes, with little exploration
# (epsilon from 0.1: from 1.0 its random moves and Adam at 1e-3 wrecked what it knew, 2 % greedy on
# the comb after 200 episodes) and a tenth of the recipe's step size. It sees the obstacles, so it
# can wait and go round; the one-hot cell (the default before) learnt one fixed path and ended
# where the blind shortest path does. Measured on the 25 classroom mazes and 6 painted mazes whose
# shortest path a patrol or a random walker crosses, 3 seeds, beside astar-replan, astar-static
# and the seeing agent untrained: docs/results/classroom-seeing/.
# The paper's 8 moves have no wait, so an agent the mask keeps out of a walker's way paces, and
# the -20 for a move towards an obstacle keeps it pacing to the step limit. On the third visit to
# a cell the mask lets it take the risk, without that term: on 4 mazes painted for this choice
# (not among the measured ones) no test episode at the step limit against 148 of 800, 55.6 %
# against 53.2 % (docs/results/classroom-seeing/, "Choosing on other mazes").
# When the mask lets go it used to let go of everything: the agent then stepped onto the walker
# itself (43 of 73 deaths on the painted spiral, one seed) and, out of patience, could pace by the
# start to the step limit. ``reach-shortest`` keeps it off an obstacle's own cell and, out of
# patience, to the blind planner's moves: chosen on the same 4 mazes (60.0 % against 55.6 %, no
# episode at the step limit), then on the 31 measured ones 94.7 % against 94.0 %, no episode at
# the step limit against 8, no maze under astar-static (docs/results/classroom-seeing/,
# "Taking the risk better").
PRESETS["classroom"] = {
    **{k: v for k, v in FAMILY_PRESETS["seeing"].items() if k != "episodes"},
    "episodes": 200,
    "epsilon_start": 0.1,
    "learning_rate": 1e-4,
    "mask_patience": 3,
    "mask_risk": "reach-shortest",
    "obstacle_penalty": 0.0,
}
#: The preset the app starts from.
APP_DEFAULT = "classroom"
#: The shipped agent a preset's run starts from (a name of ``agents.runs.shipped.SHIPPED_AGENTS``).
PRESET_STARTS = {"classroom": "seeing-agent"}
#: What the screen calls each preset.
PRESET_LABELS = {
    "paper": "the paper's DDQNA",
    "classroom": "classroom DDQNA (beyond the paper)",
}


def preset_settings(name: str) -> dict[str, Any]:
    """The settings of preset ``name`` (a copy; one-maze or family); ``AgentError`` names the
    presets for an unknown one."""
    every = {**PRESETS, **FAMILY_PRESETS}
    if name not in every:
        raise AgentError(f"unknown preset {name!r}; use one of {', '.join(every)}")
    return dict(every[name])


def preset_config(name: str, **overrides: Any) -> AgentConfig:
    """``AgentConfig`` of preset ``name`` with ``overrides`` on top (``algo`` among them)."""
    settings = {**preset_settings(name), **overrides}
    return AgentConfig.for_algo(settings.pop("algo"), **settings)


def app_default(algo: str, **overrides: Any) -> AgentConfig:
    """The app's settings for ``algo``: the ``APP_DEFAULT`` preset for its algorithm, the paper's
    defaults for the others (they are there to compare with)."""
    if algo == PRESETS[APP_DEFAULT]["algo"]:
        return preset_config(APP_DEFAULT, **overrides)
    return AgentConfig.for_algo(algo, **overrides)


@functools.cache
def _settings_of(name: str) -> dict[str, Any]:
    """The settings of preset ``name``, or of the paper's algorithm ``name``, as ``to_dict`` gives
    them, episodes aside (built once: the train screen asks every frame; never changed)."""
    config = preset_config(name) if name in PRESETS else AgentConfig.for_algo(name)
    return {k: v for k, v in config.to_dict().items() if k != "episodes"}


def beyond_paper(config: AgentConfig) -> dict[str, Any]:
    """The settings of ``config`` that differ from the paper's for its algorithm (what makes a run
    "beyond the paper"), episodes aside: those are the teacher's to choose."""
    theirs = _settings_of(config.algo)
    return {k: v for k, v in config.to_dict().items() if k != "episodes" and theirs.get(k) != v}


def preset_of(config: AgentConfig) -> str | None:
    """The preset ``config`` is (whatever its episode count), or None when its settings are the user's own."""
    mine = {k: v for k, v in config.to_dict().items() if k != "episodes"}
    return next((name for name in PRESETS if mine == _settings_of(name)), None)
