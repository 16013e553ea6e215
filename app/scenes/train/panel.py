"""``TrainPanel``: everything the train scene draws besides its widgets.

The maze with its overlays (Q heatmap, A* path, trail, the last action in the colour of its
source), the slider labels, and the side panel's layout: its text column (what it says is
``app.scenes.train.readout``) and as many live plots as fit. Every number the plots' headers
show is the one the text shows (the same window, the same value).
"""

from __future__ import annotations

import time

import numpy as np
import pygame

from agents.learning.algorithms import algorithm
from app.scenes.train import readout, watching
from app.scenes.train.readout import TEST_COLOUR, TRAIN_COLOUR, fmt_whole, speed_text
from app.ui.maze_view import ASTAR_PATH, SOURCE_COLOURS, TRAIL
from app.ui.panel import TextPanel, draw_panel
from app.ui.plots import PlotPanel
from app.ui.theme import ACCENT, PANEL_BORDER, SIZE_BODY, SIZE_SMALL, TEXT, TEXT_DIM

#: The text's width (1x px) beside the plots' own column, and the least width of that column.
TEXT_COLUMN, PLOT_COLUMN = 430, 190


class TrainPanel:
    """Draws the train scene's maze view and side panel from its controller."""

    def __init__(self, scene):
        self.scene = scene
        self.text = TextPanel(scene.game.text, scene.game.px(12))
        #: The plots have a column of their own beside the text (a wide panel, ``_draw_side``).
        self.split = False
        self.plots = {
            "goal": PlotPanel("goal rate %", TRAIN_COLOUR, y_range=(0, 100)),
            "reward": PlotPanel("episode reward", (120, 170, 255), smooth=100, robust=True),
            "steps": PlotPanel("steps per episode", (255, 170, 60), smooth=100),
        }
        self._heat = None
        self._heat_key = None
        #: True once this frame's text has placed the fix button (else it is hidden)
        self.fix_placed = False

    def on_wheel(self, pos, dy: int) -> bool:
        """The wheel scrolls the column under the pointer."""
        return self.text.on_wheel(pos, dy)

    def q_changed(self) -> None:
        """A new Q map: the heatmap surface is rebuilt at the next draw."""
        self._heat = None

    # ------------------------------------------------------------------ maze
    def draw(self, surface: pygame.Surface) -> None:
        """The maze view, the slider labels and the side panel."""
        self._draw_maze(surface)
        self._draw_side(surface)
        self._draw_labels(surface)

    def _draw_maze(self, surface: pygame.Surface) -> None:
        scene, c = self.scene, self.scene.controller
        r, env, maze = scene.game.renderer, c.run.env, c.maze
        vp = scene.viewport
        grid = c.q_grid
        if scene.show_q and grid is not None and getattr(c, "q_maze", None) is maze:
            key = (vp.cell, id(grid), id(maze))
            if self._heat is None or self._heat_key != key:
                values, greedy, _ = grid
                mask = ~maze.walls.copy()
                mask[maze.start] = mask[maze.goal] = False
                heat = r.base(maze.walls, maze.start, maze.goal, vp.cell).copy()
                heat.blit(r.heatmap_surface(vp.cell, values, greedy, mask), (0, 0))
                self._heat = heat.convert() if pygame.display.get_surface() is not None else heat
                self._heat_key = key
            surface.blit(self._heat, (vp.x, vp.y))
        else:
            r.draw_maze(surface, vp, maze.walls, maze.start, maze.goal)
        if scene.show_astar:
            path = env.guidance.path(env.agent)
            if path and len(path) > 1:
                r.draw_path(surface, vp, path, ASTAR_PATH, max(2, vp.cell // 9), dots=False)
        if scene.show_trail:
            r.draw_path(surface, vp, c.run.path, TRAIL, max(2, vp.cell // 7))
        r.draw_ends(surface, vp, maze.start, maze.goal)
        r.draw_obstacle_layer(surface, vp, maze, env.obstacle_cells)
        if c.last is not None and not c.last.episode_done:
            r.draw_arrow(surface, vp, c.last.cell_before, c.last.action, SOURCE_COLOURS[c.last.source])
        r.draw_agent(surface, vp, env.agent)
        cell = scene.q_pinned or scene.hover
        if cell is not None and scene.show_q and vp.cell_at(vp.centre(cell)) == cell:
            r.draw_outline(surface, vp, cell, ACCENT, 2)

    def _draw_labels(self, surface: pygame.Surface) -> None:
        scene, g = self.scene, self.scene.game
        c = scene.controller
        size = g.px(SIZE_BODY)
        if scene.speed_label_rect is not None:
            g.text.draw(surface, speed_text(c), scene.speed_label_rect.midleft, size, TEXT, anchor="midleft")
        if scene.p_label_rect is not None:
            colour = TEXT if algorithm(scene.algo).guided and not c.watching else TEXT_DIM
            g.text.draw(
                surface,
                f"p {c.run.guidance_p:.2f}",
                scene.p_label_rect.midleft,
                size,
                colour,
                anchor="midleft",
            )

    # ------------------------------------------------------------------ side panel
    def _draw_side(self, surface: pygame.Surface) -> None:
        """The panel: sliders (widgets) on top, then the text lines, then as many plots as fit."""
        scene, g = self.scene, self.scene.game
        rect = scene.panel_rect
        draw_panel(surface, rect)
        body = pygame.Rect(rect.x, scene.panel_text_top, rect.width, rect.bottom - scene.panel_text_top)
        # a wide panel (the 1x window's room beside the square maze) puts the plots in a column
        # of their own: the text keeps the whole height, so the numbers, the Q values and the
        # last step's reward terms stay on screen while training runs (the explanations scroll)
        text_w = g.px(TEXT_COLUMN)
        self.split = not scene.projector and body.width >= text_w + g.px(PLOT_COLUMN)
        if self.split:
            column = pygame.Rect(body.x + text_w, body.y, body.width - text_w, body.height)
            body = pygame.Rect(body.x, body.y, text_w, body.height)
        self.text.begin(body)
        self.text.marker_size = g.px(SIZE_SMALL)
        self.fix_placed = False  # the readout places the fix button when it offers one
        readout.fill(self, body)
        gap = g.px(6)
        one = PlotPanel.min_height(g.text, g.px(SIZE_SMALL))
        need = self.text.content_height()
        if self.split:
            self.text.draw(surface, background=False)
            self._hide_fix_unless_placed()
            pygame.draw.line(
                surface, PANEL_BORDER, (column.x, column.y + g.px(4)), (column.x, column.bottom - g.px(8))
            )
            area = column.inflate(-2 * g.px(10), -g.px(16))
            count = max(1, min(3, (area.height + gap) // (one + g.px(40) + gap)))
            self._draw_plots(surface, area, count)
            return
        if scene.projector:  # the numbers first; plots only in the room they leave
            count = min(3, max(0, (body.height - need) // (one + gap)))
            if count == 0:
                self.text.draw(surface, background=False)
                self._hide_fix_unless_placed()
                return
            plots_h = min(body.height - need, count * (one + g.px(110) + gap))
        else:
            count = next(
                (n for n in (3, 2) if need + n * (one + gap) <= body.height),
                2 if body.height >= 4 * (one + gap) else 1,
            )
            plots_h = max(count * (one + gap), body.height - need)
            plots_h = min(plots_h, count * (one + g.px(110) + gap))
        self.text.rect = pygame.Rect(body.x, body.y, body.width, body.height - plots_h)
        self.text.draw(surface, background=False)
        self._hide_fix_unless_placed()
        area = pygame.Rect(rect.x + g.px(10), self.text.rect.bottom, rect.width - g.px(20), plots_h - g.px(8))
        self._draw_plots(surface, area, count)

    def _hide_fix_unless_placed(self) -> None:
        button = getattr(self.scene, "fix_button", None)
        if button is not None and button.visible and not self.fix_placed:
            button.hide()

    def _draw_plots(self, surface: pygame.Surface, area: pygame.Rect, count: int) -> None:
        g, c = self.scene.game, self.scene.controller
        small = g.px(SIZE_SMALL)
        gap = g.px(6)
        h = (area.height - gap * (count - 1)) // count
        now = time.perf_counter()
        rate = f"{c.goal_rate[-1]:.0f}" if c.goal_rate else "–"
        test = f"{100 * c.eval_rows[-1]['goal_rate']:.0f}" if c.eval_rows else "–"
        mean = c.reward_mean
        steps_mean = float(np.mean(c.steps[-100:])) if c.steps else None
        specs = [
            (
                "goal",
                c.goal_rate,
                "goal rate (%), last 100 episodes",
                watching.plot_value(c) if c.watching else f"training {rate} · test {test}",
                [(r["episode"], 100 * r["goal_rate"]) for r in c.eval_rows],
            ),
            (
                "reward",
                c.rewards,
                "episode reward (points)",
                "mean of last 100: " + fmt_whole(mean),
                None,
            ),
            (
                "steps",
                c.steps,
                "steps per episode",
                "mean of last 100: " + ("–" if steps_mean is None else f"{steps_mean:.0f}"),
                None,
            ),
        ][:count]
        for i, (key, series, title, value, points) in enumerate(specs):
            if self.split:  # the plots' own narrow column: the value keeps its room, the title is short
                title = {"goal": "goal %", "reward": "reward", "steps": "steps"}[key]
            rect = pygame.Rect(area.x, area.y + i * (h + gap), area.width, h)
            self.plots[key].draw(
                surface,
                rect,
                series,
                g.text,
                small,
                now,
                title=title,
                value=value,
                points=points,
                points_colour=TEST_COLOUR,
            )
