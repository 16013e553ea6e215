"""The train view's keys: one table for the key handler and the F1 help (``app.core.keys``), and
the help of a watched pre-trained agent made from it (``WATCH_KEYS``: the same keys less those
that train, save or set). Shift does not matter: Shift++ is + on most keyboards."""

from __future__ import annotations

import dataclasses

import pygame

from app.core.keys import KeyMap, KeyRow, Press


def _press(key: int, action: str, *args) -> Press:
    return Press(key, action, args, ctrl=False)


TRAIN_KEYS = KeyMap(
    (
        KeyRow(
            "Space",
            "Starts or pauses training; a finished run trains 500 episodes more.",
            (_press(pygame.K_SPACE, "play_pause"),),
        ),
        KeyRow(
            "N",
            "Takes one step, so you can follow a single move and its reward.",
            (_press(pygame.K_n, "single_step"),),
        ),
        KeyRow(
            "E",
            "Runs to the end of the current episode, then pauses.",
            (_press(pygame.K_e, "finish_episode"),),
        ),
        KeyRow(
            "+ / −",
            "Trains faster or slower (from 1 step a second to as fast as the computer can).",
            tuple(
                _press(k, "faster")
                for k in (pygame.K_PLUS, pygame.K_EQUALS, pygame.K_KP_PLUS, pygame.K_RIGHTBRACKET)
            )
            + tuple(_press(k, "slower") for k in (pygame.K_MINUS, pygame.K_KP_MINUS, pygame.K_LEFTBRACKET)),
        ),
        KeyRow(
            "A",
            "Shows or hides the shortest (A*) path from the agent's cell to the goal.",
            (_press(pygame.K_a, "toggle", "astar"),),
        ),
        KeyRow(
            "Q",
            "Colours each cell by the network's best value and shows its chosen move; "
            "point at or click a cell for all eight values.",
            (_press(pygame.K_q, "toggle", "q"),),
        ),
        KeyRow(
            "T", "Shows or hides the agent's path in this episode.", (_press(pygame.K_t, "toggle", "trail"),)
        ),
        KeyRow(
            "D",
            "Shows or hides the details: reward terms, move counts, colours, plots.",
            (_press(pygame.K_d, "toggle_details"),),
        ),
        KeyRow(
            "R",
            "Restarts training from episode 1 (asks first when the run is not saved).",
            (_press(pygame.K_r, "choose_algo_restart"),),
        ),
        KeyRow(
            "Ctrl+S",
            "Saves the run to saves/runs/, as the train command does.",
            (Press(pygame.K_s, "save_run", ctrl=True),),
        ),
        KeyRow("Settings…", "Changes episodes, ε decay, p, γ, learning rate, the tests and the maze family."),
        KeyRow("ε (epsilon)", "The chance of a random move while training; it shrinks every episode."),
        KeyRow("p", "DDQNA only: the chance that a training move is A*'s shortest-path move."),
    )
)

#: What a watched agent's help says differently, and the rows it leaves out (nothing trains).
_WATCH_WORDS = {
    "Space": "Starts or pauses the agent; when it has run all its episodes, it runs more.",
    "+ / −": "Runs faster or slower (from 1 step a second to as fast as the computer can).",
}
_WATCH_LEAVES_OUT = {"R", "Ctrl+S", "Settings…", "ε (epsilon)", "p"}

WATCH_KEYS = KeyMap(
    [
        dataclasses.replace(row, help=_WATCH_WORDS.get(row.keys, row.help))
        for row in TRAIN_KEYS.rows
        if row.keys not in _WATCH_LEAVES_OUT
    ]
    + [
        KeyRow(
            "No training", "The agent was trained beforehand: ε 0, A* p 0, its network never changes here."
        )
    ]
)
