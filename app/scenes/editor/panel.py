"""The editor's side panel: whether the maze can be trained, the tool, the selection, the colours
and the hints (``EditorPanel``, a mixin of ``EditorScene``; what it needs of the scene is
``EditorPanelHost``)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Protocol

import pygame

from app.scenes.editor.keys import EDITOR_KEYS, TOOL_LABELS
from app.scenes.editor.model import EditorModel
from app.scenes.editor.search import CLOSED, FRONTIER, SearchAnimation
from app.scenes.editor.tools import MOTION_LABELS
from app.ui.maze_view import LEGEND, SHORTEST, WAYPOINT
from app.ui.panel import TextPanel, draw_panel
from app.ui.text import fit_text
from app.ui.theme import ACCENT, BAD, GOOD, SIZE_BODY, SIZE_HEAD, SIZE_SMALL, TEXT, TEXT_DIM
from app.ui.wording import cell_name, count
from sim.constants import Cell
from sim.motions import motion_legend

if TYPE_CHECKING:  # the game is handed to a scene; a scene never imports it
    from app.core.game import Game


class EditorPanelHost(Protocol):
    """What ``EditorPanel`` needs of the scene it is mixed into (``EditorScene``; the app's host
    test checks that the scene has all of it and that the mixin uses nothing else)."""

    game: Game
    model: EditorModel
    panel: TextPanel
    panel_rect: pygame.Rect
    #: where the panel's text starts, below the tool palette
    panel_text_top: int
    status_problem: str | None
    status_path: list[Cell] | None
    search: SearchAnimation | None
    tool: str
    motion: str
    selected: Cell | None
    hover: Cell | None

    @property
    def projector(self) -> bool: ...


class EditorPanel:
    """Draws the panel below the tool palette."""

    def _draw_panel(self: EditorPanelHost, surface: pygame.Surface) -> None:
        g, m, t = self.game, self.model, self.panel
        head, body, small = g.px(SIZE_HEAD), g.px(SIZE_BODY), g.px(SIZE_SMALL)
        draw_panel(surface, self.panel_rect)
        t.begin(
            pygame.Rect(
                self.panel_rect.x,
                self.panel_text_top,
                self.panel_rect.width,
                self.panel_rect.bottom - self.panel_text_top,
            )
        )
        t.marker_size = small
        name = fit_text(g.text, m.name, head, self.panel_rect.width - 2 * t.pad, bold=True)
        size = (
            f"{m.rows} x {m.cols}, {count(int(m.walls.sum()), 'wall')}, {count(len(m.obstacles), 'obstacle')}"
        )
        if not self.projector:
            t.add(name, head, ACCENT, bold=True)
            t.add(size, body, TEXT_DIM)
        # on a projector the palette leaves a few rows: whether the maze can be trained comes first
        if self.status_problem and self.projector:  # one paragraph; the name is on the next line
            problem = self.status_problem.removeprefix(f"{m.name}: ")
            t.add(f"Cannot be trained: {problem}", small, BAD, bold=True, gap_after=g.px(6))
        elif self.status_problem:
            t.add("Cannot be trained:", body, BAD, bold=True)
            t.add(self.status_problem, small, BAD, gap_after=g.px(6))
        elif self.search is None or not self.projector:  # a search runs on a valid maze only
            steps = len(self.status_path) - 1 if self.status_path else 0
            t.add(f"Valid: shortest path {count(steps, 'step')}", body, GOOD, bold=True, gap_after=g.px(6))
        if self.search is not None:
            t.add(self.search.caption(), small, TEXT, gap_after=g.px(2))
            t.add_swatches([(FRONTIER, "frontier (to look at)"), (CLOSED, "closed (done)")], small, g.px(6))
        if self.projector:  # then its name and size; the palette above shows the tool and the motion
            t.add(name, body, ACCENT, bold=True, right=f"{m.rows} x {m.cols}", right_colour=TEXT)
            t.add(size.split(", ", 1)[1], small, TEXT_DIM, gap_after=g.px(4))
        t.add(
            f"tool: {TOOL_LABELS[self.tool]}",
            small,
            TEXT,
            right=f"new obstacles: {MOTION_LABELS[self.motion]}",
            right_colour=TEXT,
        )
        if self.selected is not None and self.selected in m.obstacles:
            motion, waypoints = m.obstacles[self.selected]
            t.add(
                f"selected obstacle at {cell_name(self.selected)}: {MOTION_LABELS[motion]}, "
                f"{count(len(waypoints), 'waypoint')}",
                small,
                TEXT,
            )
        t.add(
            cell_name(self.hover) if self.hover is not None else "point at a cell",
            small,
            TEXT_DIM,
            gap_after=g.px(6),
        )
        t.add("Colours", small, TEXT_DIM)
        t.add_swatches(
            [(colour, label) for label, colour in LEGEND]
            + [(SHORTEST, "A* path"), (WAYPOINT, "patrol route")],
            small,
        )
        t.add(f"letters on obstacles: {motion_legend()}", small, TEXT_DIM, gap_after=g.px(6))
        for text in (
            () if self.projector else EDITOR_KEYS.hints()
        ):  # on a projector the maze needs the room; F1 has them
            t.add(text, small, TEXT_DIM)
        t.add("F1: every key, with what it does", small, TEXT_DIM)
        t.draw(surface, background=False)
