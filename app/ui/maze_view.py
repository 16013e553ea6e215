"""``MazeRenderer``: draws a maze and its overlays on a surface. It reads state and never changes it.

Colours follow the paper's figures: walls blue, start green, goal red, dynamic obstacles
yellow, the agent a white disc (a token, not a cross: a cross reads as "crashed"), the agent's
path purple; start and goal carry their file letters S and G. The shortest (A*) path is pink,
not the paper's red, so it never reads as the goal, and it stops at the edge of S and G
(``draw_ends``) so their letters stay readable. Obstacles carry their motion's letter (R, P,
F, ...: ``sim.motions``) and a patrol its route in every view (``draw_obstacle_layer``). The static
layer (free cells, walls, start, goal) is built from cached tiles once per (maze, cell size)
and blitted every frame; overlays (paths, obstacles, agent, arrows, Q heatmap) go on top.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from dataclasses import dataclass

import numpy as np
import pygame

from app.ui.text import TextCache
from sim.constants import DELTAS, Cell
from sim.motions import MOTIONS, patrol_route

FREE = (26, 29, 38)
GRID = (48, 53, 68)
WALL = (40, 92, 226)
WALL_EDGE = (72, 124, 250)
START = (40, 200, 70)
GOAL = (228, 36, 36)
OBSTACLE = (255, 212, 0)
AGENT = (245, 248, 255)
AGENT_OUTLINE = (0, 0, 0)
TRAIL = (178, 90, 255)
SHORTEST = (255, 110, 200)
ASTAR_PATH = (255, 150, 215)
WAYPOINT = (255, 240, 140)
SELECTED = (255, 255, 255)
#: Colour of an action by where it came from (Trainer.step() StepResult.source).
SOURCE_COLOURS = {"random": (255, 150, 30), "astar": (255, 70, 140), "network": (50, 215, 255)}
#: The cell colours a class needs explained (the panels' legend).
LEGEND = (("start", START), ("goal", GOAL), ("wall", WALL), ("moving obstacle", OBSTACLE), ("agent", AGENT))
#: Letters drawn on obstacles by motion (every view); none is a letter of the maze file format (.#SGO).
MOTION_LETTERS = {name: kind.letter for name, kind in MOTIONS.items()}
#: Q heatmap ramp: low -> high value.
HEAT_STOPS = ((36, 28, 58), (28, 100, 140), (70, 226, 184))
#: The Q map's colours span these percentiles of the cells' values; the cells beyond take the end
#: colours. A cell the agent never reaches (for the seeing agent, a view unlike any it trained on)
#: can be worth thousands more than every other cell, and with the full range all the others
#: were the same dark colour.
HEAT_PERCENTILES = (5.0, 95.0)


def heat_range(values: np.ndarray) -> tuple[float, float]:
    """The values at the ends of the Q map's colour scale (``HEAT_PERCENTILES`` of the finite
    ``values``; NaN, NaN when there are none)."""
    finite = np.asarray(values, dtype=float)
    finite = finite[np.isfinite(finite)]
    if finite.size == 0:
        return math.nan, math.nan
    lo, hi = np.percentile(finite, HEAT_PERCENTILES)
    return float(lo), float(hi)


@dataclass(frozen=True)
class Viewport:
    """Where a rows x cols grid sits on screen: top-left pixel and cell size in pixels."""

    x: int
    y: int
    cell: int
    rows: int
    cols: int

    @classmethod
    def fit(cls, rect: pygame.Rect, rows: int, cols: int, max_cell: int = 96) -> "Viewport":
        """The largest square cells that fit ``rect``, centred in it."""
        cell = max(2, min(rect.width // cols, rect.height // rows, max_cell))
        x = rect.x + (rect.width - cell * cols) // 2
        y = rect.y + (rect.height - cell * rows) // 2
        return cls(x, y, cell, rows, cols)

    @property
    def rect(self) -> pygame.Rect:
        """The grid's pixel rect."""
        return pygame.Rect(self.x, self.y, self.cell * self.cols, self.cell * self.rows)

    def cell_rect(self, cell: Cell) -> pygame.Rect:
        """Pixel rect of ``cell``."""
        return pygame.Rect(self.x + cell[1] * self.cell, self.y + cell[0] * self.cell, self.cell, self.cell)

    def centre(self, cell: Cell) -> tuple[int, int]:
        """Pixel centre of ``cell``."""
        return (self.x + cell[1] * self.cell + self.cell // 2, self.y + cell[0] * self.cell + self.cell // 2)

    def cell_at(self, pos) -> Cell | None:
        """The cell under pixel ``pos``, or ``None`` outside the grid."""
        c = (int(pos[0]) - self.x) // self.cell
        r = (int(pos[1]) - self.y) // self.cell
        if 0 <= r < self.rows and 0 <= c < self.cols:
            return (int(r), int(c))
        return None


def heat_colour(t: float) -> tuple[int, int, int]:
    """The heatmap colour of ``t`` in [0, 1]."""
    t = min(max(float(t), 0.0), 1.0) * (len(HEAT_STOPS) - 1)
    i = min(int(t), len(HEAT_STOPS) - 2)
    f = t - i
    a, b = HEAT_STOPS[i], HEAT_STOPS[i + 1]
    return tuple(int(a[k] + (b[k] - a[k]) * f) for k in range(3))


class MazeRenderer:
    """Draws mazes and overlays; caches tiles and the static layer per cell size."""

    def __init__(self, base_cache_size: int = 8):
        self._tiles: dict[tuple[str, int], pygame.Surface] = {}
        self._bases: OrderedDict[tuple, pygame.Surface] = OrderedDict()
        self._base_cache_size = base_cache_size
        self._text = None

    # ------------------------------------------------------------------ static layer
    def tile(self, kind: str, px: int) -> pygame.Surface:
        """A cached ``px`` x ``px`` tile: 'free', 'wall', 'start' or 'goal'."""
        key = (kind, px)
        tile = self._tiles.get(key)
        if tile is not None:
            return tile
        tile = pygame.Surface((px, px))
        colour = {"free": FREE, "wall": WALL, "start": START, "goal": GOAL}[kind]
        tile.fill(colour)
        if px >= 10:
            if kind == "wall":
                edge = max(1, px // 16)
                pygame.draw.rect(tile, WALL_EDGE, (0, 0, px, px), width=edge)
            else:
                pygame.draw.rect(tile, GRID, (0, 0, px, px), width=1)
        if kind in ("start", "goal") and px >= 16:
            if self._text is None:
                if not pygame.font.get_init():  # the headless screenshot command draws without the app
                    pygame.font.init()
                self._text = TextCache(capacity=16)
            letter = self._text.render(
                "S" if kind == "start" else "G", max(8, int(px * 0.5)), (255, 255, 255), bold=True
            )
            tile.blit(letter, letter.get_rect(center=(px // 2, px // 2)))
        self._tiles[key] = tile
        return tile

    def base(self, walls: np.ndarray, start: Cell | None, goal: Cell | None, px: int) -> pygame.Surface:
        """The static layer (free cells, walls, start, goal) of a grid at ``px`` per cell, cached."""
        walls = np.asarray(walls, dtype=bool)
        key = (walls.tobytes(), walls.shape, start, goal, px)
        surf = self._bases.get(key)
        if surf is not None:
            self._bases.move_to_end(key)
            return surf
        rows, cols = walls.shape
        surf = pygame.Surface((cols * px, rows * px))
        free, wall = self.tile("free", px), self.tile("wall", px)
        for r in range(rows):
            for c in range(cols):
                surf.blit(wall if walls[r, c] else free, (c * px, r * px))
        if start is not None:
            surf.blit(self.tile("start", px), (start[1] * px, start[0] * px))
        if goal is not None:
            surf.blit(self.tile("goal", px), (goal[1] * px, goal[0] * px))
        self._bases[key] = surf
        if len(self._bases) > self._base_cache_size:
            self._bases.popitem(last=False)
        return surf

    def draw_ends(self, surface: pygame.Surface, vp: Viewport, start: Cell | None, goal: Cell | None) -> None:
        """The start and goal tiles again, over the paths drawn since the maze (their S and G stay readable)."""
        for kind, cell in (("start", start), ("goal", goal)):
            if cell is not None:
                surface.blit(self.tile(kind, vp.cell), vp.cell_rect(cell))

    def draw_obstacle_layer(self, surface: pygame.Surface, vp: Viewport, maze, cells=None) -> None:
        """Patrol routes (the cells they walk), the obstacles at ``cells`` (default: their start cells,
        in ``maze.obstacles`` order) and each one's motion letter (``MOTION_LETTERS``)."""
        cells = [o.cell for o in maze.obstacles] if cells is None else [tuple(c) for c in cells]
        for obstacle in maze.obstacles:
            if obstacle.motion == "patrol" and obstacle.waypoints:
                route = patrol_cells(maze.walls, obstacle.cell, obstacle.waypoints)
                self.draw_path(surface, vp, route, WAYPOINT, max(1, vp.cell // 12), dots=False)
        self.draw_obstacles(surface, vp, cells)
        if vp.cell >= 14:
            for obstacle, cell in zip(maze.obstacles, cells):
                self.draw_letter(surface, vp, cell, MOTION_LETTERS[obstacle.motion], (40, 34, 0))

    def draw_maze(
        self, surface: pygame.Surface, vp: Viewport, walls: np.ndarray, start: Cell | None, goal: Cell | None
    ) -> None:
        """Blit the static layer at the viewport."""
        surface.blit(self.base(walls, start, goal, vp.cell), (vp.x, vp.y))

    # ------------------------------------------------------------------ overlays
    def heatmap_surface(
        self, px: int, values: np.ndarray, greedy: np.ndarray | None, mask: np.ndarray
    ) -> pygame.Surface:
        """A grid-sized transparent surface: cell colour by ``values`` and greedy-action arrows where ``mask``."""
        rows, cols = values.shape
        surf = pygame.Surface((cols * px, rows * px), pygame.SRCALPHA)
        picked = values[mask]
        if picked.size == 0:
            return surf
        lo, hi = heat_range(picked)
        span = hi - lo if hi > lo else 1.0
        inset = 1 if px >= 10 else 0
        for r, c in zip(*np.nonzero(mask)):
            t = min(1.0, max(0.0, (float(values[r, c]) - lo) / span))
            pygame.draw.rect(
                surf, (*heat_colour(t), 235), (c * px + inset, r * px + inset, px - 2 * inset, px - 2 * inset)
            )
            if greedy is not None and px >= 12:
                self._arrow(
                    surf,
                    (c * px + px // 2, r * px + px // 2),
                    int(greedy[r, c]),
                    px * 0.36,
                    (235, 240, 250),
                    max(1, px // 18),
                )
        return surf

    @staticmethod
    def _arrow(
        surface: pygame.Surface,
        centre,
        action: int,
        length: float,
        colour,
        width: int,
        from_centre: bool = False,
    ) -> None:
        """An arrow of ``length`` pixels for ``action``: centred on ``centre`` or starting there."""
        dr, dc = DELTAS[action]
        norm = math.hypot(dr, dc)
        ux, uy = dc / norm, dr / norm
        cx, cy = centre
        if from_centre:
            x0, y0, x1, y1 = cx, cy, cx + ux * length, cy + uy * length
        else:
            x0, y0, x1, y1 = cx - ux * length, cy - uy * length, cx + ux * length, cy + uy * length
        pygame.draw.line(surface, colour, (x0, y0), (x1, y1), width)
        head = max(3.0, length * 0.55 if not from_centre else length * 0.38)
        px_, py_ = -uy, ux
        left = (x1 - ux * head + px_ * head * 0.6, y1 - uy * head + py_ * head * 0.6)
        right = (x1 - ux * head - px_ * head * 0.6, y1 - uy * head - py_ * head * 0.6)
        pygame.draw.polygon(surface, colour, [(x1, y1), left, right])

    def draw_arrow(
        self, surface: pygame.Surface, vp: Viewport, cell: Cell, action: int, colour, scale: float = 0.95
    ) -> None:
        """The arrow of ``action`` leaving ``cell`` (the last action), with a dark outline."""
        length = vp.cell * scale
        width = max(2, vp.cell // 7)
        self._arrow(surface, vp.centre(cell), action, length, AGENT_OUTLINE, width + 4, from_centre=True)
        self._arrow(surface, vp.centre(cell), action, length, colour, width, from_centre=True)

    def draw_path(
        self,
        surface: pygame.Surface,
        vp: Viewport,
        cells,
        colour,
        width: int | None = None,
        dots: bool = True,
    ) -> None:
        """A polyline through the centres of ``cells``."""
        points = []
        for cell in cells:
            point = vp.centre((int(cell[0]), int(cell[1])))
            if not points or points[-1] != point:
                points.append(point)
        if not points:
            return
        width = width or max(2, vp.cell // 6)
        if len(points) > 1:
            pygame.draw.lines(surface, colour, False, points, width)
        if dots and width > 2 and len(points) <= 400:
            radius = max(1, width // 2)
            for point in points:
                pygame.draw.circle(surface, colour, point, radius)

    def draw_obstacles(self, surface: pygame.Surface, vp: Viewport, cells, colour=OBSTACLE) -> None:
        """Dynamic obstacles: yellow rounded squares."""
        inset = max(1, vp.cell // 8)
        for cell in cells:
            rect = vp.cell_rect((int(cell[0]), int(cell[1]))).inflate(-2 * inset, -2 * inset)
            pygame.draw.rect(surface, colour, rect, border_radius=max(0, vp.cell // 6))

    def draw_agent(self, surface: pygame.Surface, vp: Viewport, cell: Cell) -> None:
        """The agent: a white disc with a black ring and a dark centre (a token, visible on every cell colour)."""
        cx, cy = vp.centre(cell)
        radius = max(3, int(vp.cell * 0.32))
        pygame.draw.circle(surface, AGENT_OUTLINE, (cx, cy), radius + max(2, vp.cell // 14))
        pygame.draw.circle(surface, AGENT, (cx, cy), radius)
        pygame.draw.circle(surface, (40, 60, 120), (cx, cy), max(1, radius // 3))

    def draw_letter(self, surface: pygame.Surface, vp: Viewport, cell: Cell, letter: str, colour) -> None:
        """A bold letter centred on ``cell`` (the motion of an obstacle in the editor)."""
        if self._text is None:
            self._text = TextCache(capacity=16)
        surf = self._text.render(letter, max(8, vp.cell // 2), colour, bold=True)
        surface.blit(surf, surf.get_rect(center=vp.centre(cell)))

    def draw_ring(
        self, surface: pygame.Surface, vp: Viewport, cell: Cell, colour, width: int | None = None
    ) -> None:
        """A circle outline on ``cell`` (waypoints, selection)."""
        pygame.draw.circle(
            surface, colour, vp.centre(cell), max(3, int(vp.cell * 0.3)), width or max(2, vp.cell // 12)
        )

    def draw_outline(
        self, surface: pygame.Surface, vp: Viewport, cell: Cell, colour, width: int | None = None
    ) -> None:
        """A rectangle outline around ``cell`` (the hovered cell, the selected obstacle)."""
        pygame.draw.rect(surface, colour, vp.cell_rect(cell), width or max(2, vp.cell // 14))


def render_maze_image(
    maze, px: int, *, path=None, obstacle_cells=None, shortest=None, renderer: MazeRenderer | None = None
) -> pygame.Surface:
    """The maze view alone, exactly ``cols * px`` by ``rows * px`` (the ``screenshot`` command)."""
    renderer = renderer or MazeRenderer()
    surf = pygame.Surface((maze.cols * px, maze.rows * px))
    vp = Viewport(0, 0, px, maze.rows, maze.cols)
    renderer.draw_maze(surf, vp, maze.walls, maze.start, maze.goal)
    if shortest:
        renderer.draw_path(surf, vp, shortest, SHORTEST, max(2, px // 8))
    if path:
        renderer.draw_path(surf, vp, path, TRAIL, max(2, px // 6))
    if shortest or path:  # the paths stop at the edge of S and G, so their letters stay readable
        renderer.draw_ends(surf, vp, maze.start, maze.goal)
    # as every view: patrol routes, the obstacles and their motion letters (R, P, ...)
    renderer.draw_obstacle_layer(surf, vp, maze, obstacle_cells)
    if path:
        renderer.draw_agent(surf, vp, tuple(path[-1]))
    return surf


def patrol_cells(walls: np.ndarray, cell: Cell, waypoints) -> list[Cell]:
    """The cells a patrol really walks (the shortest path through its waypoints, as the env
    moves it), or the straight start-waypoint list when a leg has no path (an edit in progress)."""
    route = patrol_route(np.asarray(walls, dtype=bool), tuple(cell), [tuple(w) for w in waypoints])
    return route if route is not None else [tuple(cell), *[tuple(w) for w in waypoints]]


def draw_colour_bar(surface: pygame.Surface, rect: pygame.Rect, steps: int = 48) -> None:
    """The Q heatmap's ramp, low on the left, high on the right."""
    for i in range(steps):
        x0 = rect.x + rect.width * i // steps
        x1 = rect.x + rect.width * (i + 1) // steps
        pygame.draw.rect(surface, heat_colour(i / (steps - 1)), (x0, rect.y, max(1, x1 - x0), rect.height))
    pygame.draw.rect(surface, GRID, rect, 1)
