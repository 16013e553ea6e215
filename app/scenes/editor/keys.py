"""The editor's keys: one table that the key handler, the F1 help, the side panel's hints and
the buttons' tooltips all read (``app.core.keys``)."""

from __future__ import annotations

import pygame

from app.core.keys import KeyMap, KeyRow, Press
from app.ui.wording import SEEING_TOOLTIP
from sim.motions import motion_legend

TOOLS = ("wall", "erase", "start", "goal", "obstacle", "waypoint")
TOOL_LABELS = {
    "wall": "Wall",
    "erase": "Erase",
    "start": "Start",
    "goal": "Goal",
    "obstacle": "Obstacle",
    "waypoint": "Waypoint",
}
#: The number key of each tool, in the palette's order.
TOOL_KEYS = dict(zip(TOOLS, (pygame.K_1, pygame.K_2, pygame.K_3, pygame.K_4, pygame.K_5, pygame.K_6)))
#: What the key of each tool is called ("1" ... "6").
TOOL_KEY_NAMES = {tool: str(number) for number, tool in enumerate(TOOLS, start=1)}

EDITOR_KEYS = KeyMap(
    (
        KeyRow(
            "left-drag",
            "Paints with the chosen tool (walls at first); dragging S, G or an obstacle moves it.",
            hint="{keys}: paint with the tool; drag S, G or an obstacle to move it",
        ),
        KeyRow("right-drag", "Erases walls, obstacles and waypoints under the mouse.", hint="{keys}: erase"),
        KeyRow(
            f"{TOOL_KEY_NAMES[TOOLS[0]]} … {TOOL_KEY_NAMES[TOOLS[-1]]}",
            "Chooses the tool: " + ", ".join(f"{TOOL_KEY_NAMES[tool]} {tool}" for tool in TOOLS) + ".",
            tuple(
                Press(TOOL_KEYS[tool], "set_tool", (tool,), name=TOOL_KEY_NAMES[tool], tip="key {key}")
                for tool in TOOLS
            ),
        ),
        KeyRow(
            "Ctrl+Z / Ctrl+Y",
            "Undoes the last change / does it again.",
            (
                Press(pygame.K_z, "undo", ctrl=True, shift=False, name="Ctrl+Z"),
                Press(pygame.K_y, "redo", ctrl=True, name="Ctrl+Y"),
                Press(pygame.K_z, "redo", ctrl=True, shift=True),
            ),
        ),
        KeyRow(
            "V",
            "Checks the maze: draws the shortest (A*) path, or says why the goal cannot be reached.",
            (Press(pygame.K_v, "validate", name="V"),),
        ),
        # A, as in the train view (P is the patrol letter)
        KeyRow(
            "A",
            "Shows or hides the shortest (A*) path, as A does in the train view.",
            (Press(pygame.K_a, "toggle_path"),),
        ),
        KeyRow(
            "S",
            "Animates the A* search: it always looks next at the frontier cell with the least "
            "distance so far plus the straight-line estimate, so the first path to the goal is the shortest.",
            (Press(pygame.K_s, "toggle_search", name="S", tip="{key}: watch A* search, step by step"),),
        ),
        KeyRow(
            "G",
            "Opens the Generate window: a random maze of a chosen size, or a blank grid.",
            (Press(pygame.K_g, "open_generate", name="G", tip="{key}: a random maze, or a blank grid"),),
            hint="Generate…: a random maze or a blank grid",
        ),
        KeyRow(
            f"{TOOL_KEY_NAMES['obstacle']}, click",
            f"Places an obstacle that moves as the menu says ({motion_legend()}).",
        ),
        KeyRow(
            f"{TOOL_KEY_NAMES['waypoint']}, click",
            "Adds a waypoint to the selected obstacle's patrol route (it becomes a P).",
        ),
        KeyRow("C", "Clears the selected obstacle's waypoints.", (Press(pygame.K_c, "clear_waypoints"),)),
        KeyRow(
            "Ctrl+O / Ctrl+S",
            "Opens a maze file / saves this one (asks before anything is lost).",
            (
                Press(pygame.K_o, "open_dialog", ctrl=True, name="Ctrl+O"),
                Press(pygame.K_s, "save_dialog", ctrl=True, name="Ctrl+S"),
            ),
        ),
        KeyRow(
            "T", "Trains an agent on this maze in the train view.", (Press(pygame.K_t, "train", name="T"),)
        ),
        KeyRow(
            "W",
            "Watches the pre-trained seeing agent on this maze in the train view, without training: "
            "its network alone (ε 0, no A*), with the Q map and the reward terms.",
            (Press(pygame.K_w, "seeing_agent", name="W", tip="{key}: " + SEEING_TOOLTIP),),
        ),
    )
)
