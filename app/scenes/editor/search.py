"""The editor's "A* search" animation: the frontier and the closed set growing step by step.

As PathFinding.js does, the class sees the search itself, not only its answer: every step A*
takes the frontier cell with the lowest f = g + h, closes it (its shortest distance from the
start is now known) and puts its free neighbours on the frontier. The steps come from one
``sim.astar.search_trace`` run, which closes every cell that could lie on a shortest path and
ends on ``sim.astar.shortest_path``: the path the editor, the train view and replay all draw.
The whole search takes about ``SEARCH_SECONDS`` whatever the maze's size; an edit restarts it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Protocol

import pygame

from app.scenes.editor.model import EditorModel
from app.ui.maze_view import SHORTEST, Viewport
from app.ui.wording import count
from sim.astar import search_trace

if TYPE_CHECKING:  # the game is handed to a scene; a scene never imports it
    from app.core.game import Game

#: Seconds the animation takes for a whole search (slower steps on small mazes, at most ``MAX_RATE``).
SEARCH_SECONDS = 8.0
#: Expansions per second at most, so a small maze's search is still seen one cell at a time.
MAX_RATE = 6.0
#: Seconds the finished search stays on screen with its path before it starts again: as long
#: as a search takes, time to point at the path and say why it is the shortest (S stops it).
HOLD_SECONDS = 8.0
#: Tints over the cells (not blue: the walls are blue): the frontier green, the closed set grey.
FRONTIER = (80, 220, 120)
CLOSED = (150, 150, 165)
CURRENT = (255, 255, 255)


class SearchAnimation:
    """One A* search from the maze's start to its goal, replayed expansion by expansion."""

    def __init__(self, walls, start, goal):
        """Record the search on ``walls`` (the editor's maze as it is now)."""
        self.key = (walls.tobytes(), tuple(start), tuple(goal))
        self.trace = search_trace(walls, start, goal)
        self.steps = len(self.trace.expanded)
        self.rate = min(MAX_RATE, max(1.0, self.steps / SEARCH_SECONDS))
        self.clock = 0.0
        self.closed: set = set()
        self.frontier: set = {tuple(start)}
        self.k = 0
        self._tints: dict[tuple, pygame.Surface] = {}

    def matches(self, walls, start, goal) -> bool:
        """True while the maze is the one this search ran on."""
        return self.key == (walls.tobytes(), tuple(start), tuple(goal))

    @property
    def done(self) -> bool:
        """True once every expansion is shown (the path with it)."""
        return self.k >= self.steps

    def advance(self, dt: float) -> None:
        """Move on by ``dt`` seconds; after the finished search has been held, start again."""
        self.clock += dt
        if self.done and self.clock >= self.steps / self.rate + HOLD_SECONDS:
            self.clock, self.k = 0.0, 0
            self.closed, self.frontier = set(), {self.trace.expanded[0]} if self.steps else set()
        target = min(self.steps, int(self.clock * self.rate))
        while self.k < target:  # incremental, so a frame costs the steps it shows
            cell = self.trace.expanded[self.k]
            self.closed.add(cell)
            self.frontier.discard(cell)
            self.frontier.update(c for c in self.trace.pushed[self.k] if c not in self.closed)
            self.k += 1

    def _tint(self, colour, px: int) -> pygame.Surface:
        key = (colour, px)
        if key not in self._tints:
            tile = pygame.Surface((px, px), pygame.SRCALPHA)
            tile.fill((*colour, 130))
            self._tints[key] = tile
        return self._tints[key]

    def draw(self, renderer, surface: pygame.Surface, vp: Viewport) -> None:
        """Closed cells grey, the frontier green, the cell just closed outlined; the path when done."""
        for cells, colour in ((self.closed, CLOSED), (self.frontier, FRONTIER)):
            tile = self._tint(colour, vp.cell)
            for cell in cells:
                surface.blit(tile, vp.cell_rect(cell))
        if 0 < self.k <= self.steps and not self.done:
            renderer.draw_outline(surface, vp, self.trace.expanded[self.k - 1], CURRENT, 2)
        if self.done and self.trace.path:
            renderer.draw_path(surface, vp, self.trace.path, SHORTEST)

    def caption(self) -> str:
        """One line for the panel: where the search is."""
        if self.done:
            if not self.trace.path:
                return f"A* search: {count(self.steps, 'cell')} closed, and the goal cannot be reached"
            again = max(1, round(self.steps / self.rate + HOLD_SECONDS - self.clock))
            return (
                f"A* search done: {count(self.steps, 'cell')} closed; the path is the shortest "
                f"(again in {again} s, S stops it)"
            )
        return (
            f"A* search, step {self.k} of {self.steps}: {len(self.closed)} closed (distance known), "
            f"{len(self.frontier)} on the frontier"
        )


class EditorSearchHost(Protocol):
    """What ``EditorSearch`` needs of the scene it is mixed into (``EditorScene``; the app's host
    test checks that the scene has all of it and that the mixin uses nothing else)."""

    game: Game
    model: EditorModel
    status_problem: str | None


class EditorSearch:
    """The editor's side of the animation (a mixin of ``EditorScene``, whose needs are
    ``EditorSearchHost``): the toggle, and the search kept in step with the maze being edited."""

    search: SearchAnimation | None = None

    def toggle_search(self: EditorSearchHost) -> None:
        """S / the "A* search" button: start or stop the animation (an invalid maze says why not)."""
        if self.search is not None:
            self.search = None
        elif self.status_problem:
            self.game.notify(f"no search to show: {self.status_problem}", seconds=6, error=True)
        else:
            m = self.model
            self.search = SearchAnimation(m.walls, m.start, m.goal)
        button = getattr(self, "search_button", None)
        if button is not None:
            button.select() if self.search is not None else button.unselect()

    def update_search(self: EditorSearchHost, dt: float) -> None:
        """Advance the animation; an edit starts it again on the new maze, an invalid one stops it."""
        if self.search is None:
            return
        m = self.model
        if not self.search.matches(m.walls, m.start, m.goal):
            self.search = None if self.status_problem else SearchAnimation(m.walls, m.start, m.goal)
            if self.search is None:
                self.toggle_search()  # unselects the button; status_problem keeps it off
                return
        self.search.advance(dt)
