"""The replay scene's side panel above the episode table (``ReplayPanel``, a mixin of
``ReplayScene``; what it needs of the scene is ``ReplayPanelHost``)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Protocol

import pygame

from agents.runs.folder import LoadedRun
from agents.runs.shipped import is_shipped
from app.ui.maze_view import OBSTACLE, SHORTEST, TRAIL
from app.ui.panel import TextPanel, draw_panel
from app.ui.text import fit_text
from app.ui.theme import ACCENT, BAD, GOOD, SIZE_BODY, SIZE_HEAD, SIZE_SMALL, TEXT, TEXT_DIM
from app.ui.wording import REASONS, REASONS_SHORT, SEEING_BUTTON, algo_short, run_title
from sim.constants import Cell
from sim.maze import Maze

if TYPE_CHECKING:  # the game is handed to a scene; a scene never imports it
    from app.core.game import Game

PLAY_SPEEDS = (2, 5, 10, 20, 40)


class ReplayPanelHost(Protocol):
    """What ``ReplayPanel`` needs of the scene it is mixed into (``ReplayScene``; the app's host
    test checks that the scene has all of it and that the mixin uses nothing else)."""

    game: Game
    panel: TextPanel
    panel_rect: pygame.Rect
    panel_text_rect: pygame.Rect
    run: LoadedRun
    run_dir: Path
    #: the maze the tests run on, and its shortest path
    maze: Maze
    shortest: list[Cell]
    #: the family a multi-maze run was trained on (None: one maze)
    family_spec: str | None
    episodes: list[dict]
    summary: dict | None
    goal_rate: float
    saved_note: str
    #: the episode replayed (an index into ``episodes``), the step shown, the playback speed's index
    selected: int
    t: int
    play_speed: int

    @property
    def projector(self) -> bool: ...

    @property
    def on_own_maze(self) -> bool: ...

    @property
    def testing(self) -> bool: ...

    @property
    def episode(self) -> dict | None: ...

    @property
    def length(self) -> int: ...


class ReplayPanel:
    """The run's name, the test summary, the episode being replayed and the legend."""

    def _draw_panel(self: ReplayPanelHost, surface: pygame.Surface) -> None:
        draw_panel(surface, self.panel_rect)
        self.panel.begin(self.panel_text_rect)
        self._fill_panel()
        self.panel.draw(surface, background=False)

    def heading_text(self: ReplayPanelHost, size: int, width: int) -> str:
        """The panel's heading: the train view's name for the run ("DDQNA classroom on comb", the
        shipped agent's "Seeing agent on comb"); on a projector, where it must stay one line, the
        algorithm's short name when that is too long."""
        # the shipped agent is no run of the user's: the name the editor's button gives it
        shipped = is_shipped(self.run_dir)
        name = SEEING_BUTTON if shipped else run_title(self.run.config, short=self.projector)
        title = f"{name} on {self.maze.name}"
        if not shipped and self.projector and self.game.text.font(size, True).size(title)[0] > width:
            title = f"{algo_short(self.run.algo)} on {self.maze.name}"
        return title

    def _fill_panel(self: ReplayPanelHost) -> None:
        """What a class looks for first (the run, the test goal rate, how the episode shown ends),
        then the rest, which scrolls when the column is short (``essential_height``)."""
        g, t = self.game, self.panel
        head, body, small = g.px(SIZE_HEAD), g.px(SIZE_BODY), g.px(SIZE_SMALL)
        t.marker_size = small
        width = self.panel_rect.width - 2 * t.pad
        # the title wraps, never cut; on a projector the short name, small, keeps it to one line
        t.add(
            self.heading_text(small if self.projector else head, width),
            small if self.projector else head,
            ACCENT,
            bold=True,
        )
        trained = f"the family {self.family_spec}" if self.family_spec else self.run.maze.name
        if not self.on_own_maze:
            t.add(f"on the editor's maze; trained on {trained}", small, ACCENT)
        if self.testing:
            t.add("running test episodes…", body, ACCENT)
        elif self.episodes:
            s = self.summary or {}
            ratio = s.get("path_ratio_mean")
            colour = GOOD if self.goal_rate >= 0.5 else BAD
            t.add(
                f"test goal rate {100 * self.goal_rate:.0f} % of {len(self.episodes)}",
                body,
                colour,
                bold=True,
                right="" if ratio is None or self.projector else f"path ratio {ratio:.2f}",
            )
        else:
            t.add("no test episodes yet: Run tests", body, TEXT_DIM)
        ep = self.episode
        if ep:
            reasons = REASONS_SHORT if self.projector else REASONS
            t.add(
                f"episode {self.selected + 1}: {reasons.get(ep['reason'], ep['reason'])}, "
                f"step {self.t} / {self.length - 1}",
                body,
                GOOD if ep["reason"] == "goal" else TEXT,
            )
        self.essential_height = t.content_height()
        if self.episodes and not self.testing:
            ratio = (self.summary or {}).get("path_ratio_mean")
            if ratio is not None and self.projector:
                t.add(f"path ratio {ratio:.2f} (agent / shortest)", small, TEXT_DIM)
            t.add(self.saved_note, small, TEXT_DIM)
        if self.on_own_maze:
            t.add(fit_text(g.text, self.run_dir.name, small, width), small, TEXT_DIM)
        steps = len(self.shortest) - 1 if self.shortest else 0
        t.add_swatches(
            [(TRAIL, "agent"), (SHORTEST, f"shortest ({steps} steps)"), (OBSTACLE, "obstacle")], small
        )
        t.add(f"playback {PLAY_SPEEDS[self.play_speed]} steps/s (+ / −)", small, TEXT_DIM)
