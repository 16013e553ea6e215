"""The replay scene's keys: one table for the key handler and the F1 help (``app.core.keys``).
Modifiers do not matter here: Shift++ is + on most keyboards."""

from __future__ import annotations

import pygame

from app.core.keys import KeyMap, KeyRow, Press


def _press(key: int, action: str, *args) -> Press:
    return Press(key, action, args, ctrl=None)


REPLAY_KEYS = KeyMap(
    (
        KeyRow(
            "R",
            "Runs the test episodes: the network alone, no random moves and no A* help.",
            (_press(pygame.K_r, "run_tests"),),
        ),
        KeyRow(
            "Space",
            "Plays or pauses the replay of the chosen test episode.",
            (_press(pygame.K_SPACE, "play_pause"),),
        ),
        KeyRow(
            "Left / Right",
            "Goes one step back or forward.",
            (_press(pygame.K_RIGHT, "_step", 1), _press(pygame.K_LEFT, "_step", -1)),
        ),
        KeyRow(
            "Home / End",
            "Goes to the first or the last step.",
            (_press(pygame.K_HOME, "_step", -(10**9)), _press(pygame.K_END, "_step", 10**9)),
        ),
        KeyRow(
            "Up / Down",
            "Chooses the previous or the next test episode.",
            (_press(pygame.K_DOWN, "next_episode"), _press(pygame.K_UP, "previous_episode")),
        ),
        KeyRow(
            "+ / −",
            "Plays faster or slower.",
            tuple(_press(k, "faster") for k in (pygame.K_PLUS, pygame.K_EQUALS, pygame.K_KP_PLUS))
            + tuple(_press(k, "slower") for k in (pygame.K_MINUS, pygame.K_KP_MINUS)),
        ),
        KeyRow(
            "M",
            "Tests on the editor's maze, or back on the maze the run was trained on.",
            (_press(pygame.K_m, "toggle_maze"),),
        ),
    )
)
