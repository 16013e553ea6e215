"""``TrainPanel``: everything the train scene draws besides its widgets.

The maze with its overlays (Q heatmap, A* path, trail, the last action in the colour of its
source), and the side panel: the run's state, the training and the test goal rate named
apart, the reward of the last step broken into the terms of paper Eq. 1, a colour legend,
the Q map's colour bar and the hovered cell's eight Q values, and the live plots. Every
number the plots' headers show is the one the panel shows (the same window, the same value).
"""

from __future__ import annotations

import time

import numpy as np
import pygame

from agents.learning.algorithms import algorithm
from app.scenes.train import watching
from app.ui.maze_view import ASTAR_PATH, LEGEND, SOURCE_COLOURS, TRAIL, WAYPOINT, draw_colour_bar, heat_range
from app.ui.panel import TextPanel, draw_panel
from app.ui.plots import PlotPanel
from app.ui.text import fit_text
from app.ui.theme import ACCENT, BAD, GOOD, PANEL_BORDER, SIZE_BODY, SIZE_HEAD, SIZE_SMALL, TEXT, TEXT_DIM
from app.ui.wording import (
    EPSILON_EXPLAINED,
    P_EXPLAINED,
    REASONS,
    REASONS_SHORT,
    REWARD_EXPLAINED,
    SEEING_EXPLAINED,
    beyond_paper_text,
    cell_name,
    explain_collisions,
    explain_walk,
    fmt_number,
    fmt_q,
    q_range_text,
    run_title,
    seeing_finished,
    start_hint,
    started_from_text,
    training_rate_label,
)
from sim.constants import Action
from sim.motions import motion_legend
from sim.moves import classify_move

TERM_LABELS = (
    ("move", "move"),
    ("closer", "closer to goal"),
    ("near_obstacle", "nearer an obstacle"),
    ("revisit", "revisit (−20 × visits before)"),
    ("blocked", "blocked move"),
    ("step", "step (standard)"),
    ("goal", "goal reached"),
    ("collision", "collision"),
)
SOURCE_LABELS = {"random": "random", "astar": "A*", "network": "network"}

TEST_COLOUR = (255, 90, 90)
#: The text's width (1x px) beside the plots' own column, and the least width of that column.
TEXT_COLUMN, PLOT_COLUMN = 430, 190
TRAIN_COLOUR = (90, 220, 120)


def speed_text(controller) -> str:
    """ "speed 10/s" (or "speed max")."""
    return "speed " + ("max" if controller.speed is None else f"{controller.speed}/s")


def _waiting(controller, hint: str) -> str:
    """The panel's line before the first episode has ended: ``hint`` until a step is taken."""
    return hint if controller.run.env_steps == 0 else f"first episode: step {controller.run.env.steps}"


def _fmt(value) -> str:
    return "–" if value is None else fmt_number(value, 0)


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
        self._fix_placed = False
        self._fill(body)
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
        if button is not None and button.visible and not self._fix_placed:
            button.hide()

    def _fill(self, rect: pygame.Rect) -> None:
        """The few numbers a class watches first (episode, training and test goal rate, ε, the last
        episode's reward); the rest only when the details are open (D, or the Details button)."""
        scene, g, c = self.scene, self.scene.game, self.scene.controller
        t = self.text
        head, body, small = g.px(SIZE_HEAD), g.px(SIZE_BODY), g.px(SIZE_SMALL)
        state = c.run
        width = rect.width - 2 * t.pad
        if c.watching:  # a pre-trained agent: no menu names it, and it does not train
            watching.heading(self, width, speed_text(c), head, body, small)
        elif scene.projector:  # no speed slider here: the heading's right end shows the speed
            speed = speed_text(c)
            room = width - g.text.font(body, True).size(speed)[0] - g.px(12)
            # the menu names the agent; the maze's name drops "on" before it is shortened (one line:
            # a second would push the last episode off the column)
            font = g.text.font(body, True)
            title = next(
                (x for x in (f"on {c.maze.name}", c.maze.name) if font.size(x)[0] <= room),
                fit_text(g.text, c.maze.name, body, room, bold=True),
            )
            t.add(title, body, ACCENT, bold=True, right=speed, right_colour=TEXT)
        else:
            t.add(fit_text(g.text, run_title(c.config), head, width, bold=True), head, ACCENT, bold=True)
            beyond = beyond_paper_text(c.config)  # the heading's own line: names are long
            t.add((f"{beyond}; " if beyond else "") + f"on {c.maze.name}", small, TEXT_DIM)
        # as the family line (a watched agent's heading names it)
        if state.started_from and not c.watching and (scene.details_open or not scene.projector):
            t.add(started_from_text(state.started_from, c.still_learning), small, TEXT_DIM)
        if c.family and (scene.details_open or not scene.projector):
            t.add(
                f"maze {state.maze_index + 1} of a family of {len(c.family)}, a new one each episode",
                small,
                TEXT_DIM,
            )
        episode = state.episode + (0 if c.finished else 1)
        t.add(
            f"episode {episode} / {c.config.episodes}", body, TEXT, bold=True, right=f"ε {state.epsilon:.3f}"
        )
        if scene.projector:
            self._essentials_big(body)
        else:
            self._goal_rates(body, small)
            self._last_episode(body, small)
        self._diagnosis(small)
        if c.finished and not scene.projector:  # on a projector the Play button says it
            done = f"Training finished. Train {scene.more_episodes} more, or Save run."
            done = seeing_finished(c.episodes_done, scene.more_episodes) if c.watching else done
            t.add(done, body, ACCENT, bold=True)
        if scene.show_q:
            self._q_legend(body, small, readout=scene.details_open or not scene.projector)
        if scene.details_open:
            if scene.projector:
                self._goal_rates(body, small)
            self._details(body, small)
        elif not scene.projector:  # on a projector the Details button says it
            t.add("Details (D): reward terms, moves, colours, what ε and p mean", small, TEXT_DIM)

    def _diagnosis(self, small: int) -> None:
        """Why the network alone fails its tests, in words, and the one-click fix (a button placed
        in the panel's flow; hidden while there is nothing to explain or it is scrolled away)."""
        scene, c, t = self.scene, self.scene.controller, self.text
        button = getattr(scene, "fix_button", None)
        found = c.diagnosis()
        if found is None:
            return
        hits, walk = found.collisions, found.walk
        if hits is not None:  # the test episodes ran into an obstacle: which, where, when
            others = sum(1 for o in c.maze.obstacles if o.motion == hits.motion)
            words = explain_collisions(hits, c.config.obs == "local", others, short=scene.projector)
        else:
            into = classify_move(c.maze.walls, walk.cell, walk.action) if walk.kind == "blocked" else None
            words = explain_walk(walk, into, short=scene.projector)
        t.add(words, small, BAD, bold=True)
        offer = scene.fix_offer(found)
        if offer is None or button is None:
            return
        label, action = offer

        def place(_surface: pygame.Surface, rect: pygame.Rect) -> None:
            width = min(rect.width, scene.button_width(label))
            if button.text != label:
                button.set_text(label)
            button.set_dimensions((width, rect.height))
            button.set_relative_position(rect.topleft)
            scene.fix_action = action
            self._fix_placed = True
            if not button.visible:
                button.show()

        t.add_block(scene.button_height, place, gap_after=scene.game.px(4))

    def _essentials_big(self, body: int) -> None:
        """The projector's short form: one line each, at body size, for the back of the room."""
        g, c, t = self.scene.game, self.scene.controller, self.text
        if c.watching:
            watching.goal_rate(self, TRAIN_COLOUR, body, body, note=False)
        else:
            rate = f"{c.goal_rate[-1]:.0f} %" if c.goal_rate else "–"
            t.add("training goal rate", body, TRAIN_COLOUR, right=rate, right_colour=TRAIN_COLOUR)
            test = f"{100 * c.eval_rows[-1]['goal_rate']:.0f} %" if c.eval_rows else "–"
            t.add("test goal rate", body, TEST_COLOUR, right=test, right_colour=TEST_COLOUR)
        rec = c.last_record
        if rec is None:
            t.add(_waiting(c, start_hint(c.watching, short=True)), body, TEXT_DIM, gap_after=g.px(4))
            return
        colour = GOOD if rec["reason"] == "goal" else BAD
        reason, reward = REASONS_SHORT.get(rec["reason"], rec["reason"]), _fmt(rec["reward"])
        label = f"last episode: {reason}"
        font = g.text.font(body)
        if font.size(f"{label}  {reward}")[0] > t.rect.width - 2 * t.pad:
            label = f"last: {reason}"  # one line at 2x in the narrow column
        t.add(label, body, colour, right=reward, right_colour=colour)

    def _last_episode(self, body: int, small: int) -> None:
        g, c, t = self.scene.game, self.scene.controller, self.text
        rec = c.last_record
        if rec is None:
            t.add(_waiting(c, start_hint(c.watching)), body, TEXT_DIM, gap_after=g.px(4))
            return
        colour = GOOD if rec["reason"] == "goal" else BAD
        t.add("last episode's reward", body, right=_fmt(rec["reward"]), right_colour=colour)
        t.add(
            f"{REASONS.get(rec['reason'], rec['reason'])} after {rec['steps']} steps",
            small,
            colour,
            gap_after=g.px(4),
        )

    def _goal_rates(self, body: int, small: int) -> None:
        g, c, t = self.scene.game, self.scene.controller, self.text
        if c.watching:  # every episode is the network alone: no separate test rate
            return watching.goal_rate(self, TRAIN_COLOUR, body, small)
        t.add("goal rate, mean of the last 100 episodes", small, TEXT_DIM)
        rate = f"{c.goal_rate[-1]:.0f} %" if c.goal_rate else "–"
        t.add(
            training_rate_label(c.algo),
            body,
            TRAIN_COLOUR,
            right=rate,
            right_colour=TRAIN_COLOUR,
            indent=g.px(8),
        )
        rows = c.eval_rows
        if rows:
            last = rows[-1]
            t.add(
                "test (the network alone)",
                body,
                TEST_COLOUR,
                indent=g.px(8),
                right=f"{100 * last['goal_rate']:.0f} %",
                right_colour=TEST_COLOUR,
            )
            after = f"after episode {last['episode']}" if last["episode"] else "before it trained here"
            note = f"{last['test_episodes']} greedy episodes {after}, every {c.eval_every}"
        else:
            t.add(
                "test (the network alone)",
                body,
                TEST_COLOUR,
                indent=g.px(8),
                right="–",
                right_colour=TEST_COLOUR,
            )
            note = (
                (
                    f"first after episode {c.eval_every} ({c.eval_episodes} greedy episodes)"
                    if not c.evaluator.running
                    else f"first now, before it trains here ({c.eval_episodes} greedy episodes)"
                )
                if c.evaluator is not None
                else "tests are off (Settings…)"
            )
        t.add(note, small, TEXT_DIM, indent=g.px(8), gap_after=self.scene.game.px(4))

    def _details(self, body: int, small: int) -> None:
        """The collapsible part: moves by source, the last step's reward terms (the live numbers
        first), then what ε, p and the reward mean and the colours (what may scroll)."""
        g, c, t = self.scene.game, self.scene.controller, self.text
        t.add(
            f"step {c.run.env.steps} of this episode, {c.run.env_steps:,} steps in all",
            small,
            TEXT_DIM,
            gap_after=g.px(4),
        )
        self._reward_terms(body, small)
        last = c.last
        if last is not None:
            t.add(
                f"last action {Action(last.action).name} by {SOURCE_LABELS[last.source]}",
                body,
                SOURCE_COLOURS[last.source],
                bold=True,
            )
        t.add_swatches(
            [(SOURCE_COLOURS[s], f"{SOURCE_LABELS[s]} {c.sources_total[s]:,}") for s in SOURCE_LABELS],
            small,
            gap_after=g.px(4),
        )
        mean = c.reward_mean
        t.add("episode reward, mean of the last 100", body, right="–" if mean is None else _fmt(mean))
        t.add(SEEING_EXPLAINED if c.watching else EPSILON_EXPLAINED, small, TEXT_DIM)
        if algorithm(c.algo).guided and not c.watching:
            t.add(P_EXPLAINED, small, TEXT_DIM, right=f"p {c.run.guidance_p:.2f}")
        t.add(REWARD_EXPLAINED, small, TEXT_DIM, gap_after=g.px(4))
        t.add_swatches(
            [(colour, label) for label, colour in LEGEND]
            + [(TRAIL, "agent's path"), (ASTAR_PATH, "A* path"), (WAYPOINT, "patrol route")],
            small,
            gap_after=g.px(4),
        )
        t.add(f"letters on obstacles: {motion_legend()}", small, TEXT_DIM, gap_after=g.px(4))

    def _reward_terms(self, body: int, small: int) -> None:
        c, t, g = self.scene.controller, self.text, self.scene.game
        last = c.last
        t.add(
            "reward of the last step (one move)",
            body,
            TEXT,
            bold=True,
            right="" if last is None else _fmt(last.reward),
            right_colour=ACCENT,
        )
        terms = last.reward_terms if last is not None else {}
        rewards = c.run.env.rewards
        for key, label in TERM_LABELS:
            if key not in ("move", "closer", "near_obstacle", "revisit") and key not in terms:
                continue
            value = terms.get(key)
            if key == "revisit" and value is not None and getattr(rewards, "revisit", 0):
                label = f"revisit (−20 × {round(value / rewards.revisit)} visits before)"
            if key == "collision" and last is not None and last.reason:
                label = f"collision ({REASONS_SHORT.get(last.reason, last.reason)})"
            colour = TEXT if value is not None else (110, 116, 132)
            t.add(label, small, colour, right=_fmt(value), right_colour=colour, indent=g.px(10))

    def _q_legend(self, body: int, small: int, readout: bool = True) -> None:
        """The Q map's range and colour bar; with ``readout``, the pointed cell's eight values."""
        scene, c, t, g = self.scene, self.scene.controller, self.text, self.scene.game
        grid = c.q_grid
        if grid is None:
            t.add("Q map: computing…", small, TEXT_DIM)
            return
        values, _, every = grid
        lo, hi = heat_range(values)
        t.add(
            "Q map: best value per cell",
            small,
            TEXT_DIM,
            right=q_range_text(lo, hi, trained=c.run.updates > 0 or c.watching),
            right_colour=TEXT,
        )
        t.add_block(g.px(14), draw_colour_bar, gap_after=g.px(4))
        if not readout:
            return
        cell = scene.q_pinned or scene.hover
        if (
            cell is None
            or not (0 <= cell[0] < values.shape[0] and 0 <= cell[1] < values.shape[1])
            or not np.isfinite(values[cell])
        ):
            t.add("point at a cell (click to keep it) for its eight Q values", small, TEXT_DIM)
            return
        q = every[cell]
        allowed = c.run.env.action_mask(cell).astype(bool)
        best = int(np.nanargmax(np.where(np.isfinite(q), q, -np.inf)))
        note = "" if allowed[best] else " (blocked: the agent stays put)"
        t.add(f"{cell_name(cell)}: greedy move {Action(best).name}{note}", small, ACCENT, bold=True)
        names = [a.name for a in Action]
        shown = [fmt_q(q[i]) if allowed[i] else "blocked" for i in range(8)]
        for row in range(0, 8, 4):
            t.add(
                "   ".join(f"{names[i]} {shown[i]}" for i in range(row, row + 4)),
                small,
                TEXT,
                indent=g.px(8),
            )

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
                "mean of last 100: " + _fmt(mean),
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
