"""The train panel's text column: what a class reads while a run trains.

The heading, the episode and ε, the training and the test goal rate named apart, the last
episode, why the network alone fails its tests with the one-click fix, and the details: the
last step's reward broken into the terms of paper Eq. 1, the moves by source, what ε, p and the
reward mean, the colours, and the Q map's colour bar with the pointed cell's eight Q values.
Each function adds its lines to ``panel.text`` (the ``TrainPanel`` drawing them) from
``panel.scene`` and its controller; ``TrainPanel`` lays the column out and draws the plots.
"""

from __future__ import annotations

import numpy as np
import pygame

from agents.learning.algorithms import algorithm
from app.scenes.train import watching
from app.ui.maze_view import ASTAR_PATH, LEGEND, SOURCE_COLOURS, TRAIL, WAYPOINT, draw_colour_bar, heat_range
from app.ui.text import fit_text
from app.ui.theme import ACCENT, BAD, GOOD, SIZE_BODY, SIZE_HEAD, SIZE_SMALL, TEXT, TEXT_DIM
from app.ui.wording import (
    EPSILON_EXPLAINED,
    P_EXPLAINED,
    REASONS,
    REASONS_SHORT,
    SEEING_EXPLAINED,
    beyond_paper_text,
    cell_name,
    explain_collisions,
    explain_walk,
    fmt_number,
    fmt_q,
    q_range_text,
    reward_explained,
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
#: The two goal rates' colours, in the text and in the plots alike.
TEST_COLOUR = (255, 90, 90)
TRAIN_COLOUR = (90, 220, 120)


def speed_text(controller) -> str:
    """ "speed 10/s" (or "speed max")."""
    return "speed " + ("max" if controller.speed is None else f"{controller.speed}/s")


def _waiting(controller, hint: str) -> str:
    """The panel's line before the first episode has ended: ``hint`` until a step is taken."""
    return hint if controller.run.env_steps == 0 else f"first episode: step {controller.run.env.steps}"


def fmt_whole(value) -> str:
    """A reward or a mean as a whole number; "–" for none yet."""
    return "–" if value is None else fmt_number(value, 0)


def fill(panel, rect: pygame.Rect) -> None:
    """The few numbers a class watches first (episode, training and test goal rate, ε, the last
    episode's reward); the rest only when the details are open (D, or the Details button)."""
    scene, g, c = panel.scene, panel.scene.game, panel.scene.controller
    t = panel.text
    head, body, small = g.px(SIZE_HEAD), g.px(SIZE_BODY), g.px(SIZE_SMALL)
    state = c.run
    width = rect.width - 2 * t.pad
    # once finished, the heading's right end says so instead of the speed (on a projector the
    # Play button says only "Train on", and the longer line below is past the fold)
    speed = "finished" if c.finished and scene.projector else speed_text(c)
    if c.watching:  # a pre-trained agent: no menu names it, and it does not train
        watching.heading(panel, width, speed, head, body, small)
    elif scene.projector:  # no speed slider here: the heading's right end shows the speed
        room = width - g.text.font(body, True).size(speed)[0] - g.px(12)
        # the menu names the agent; the maze's name drops "on" before it is shortened (one line:
        # a second would push the last episode off the column)
        font = g.text.font(body, True)
        title = next(
            (x for x in (f"on {c.maze.name}", c.maze.name) if font.size(x)[0] <= room),
            fit_text(g.text, c.maze.name, body, room, bold=True),
        )
        t.add(title, body, ACCENT, bold=True, right=speed, right_colour=ACCENT if c.finished else TEXT)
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
    t.add(f"episode {episode} / {c.config.episodes}", body, TEXT, bold=True, right=f"ε {state.epsilon:.3f}")
    if scene.projector:
        _essentials_big(panel, body)
    else:
        _goal_rates(panel, body, small)
        _last_episode(panel, body, small)
    _diagnosis(panel, small)
    if c.finished and not scene.projector:
        done = f"Training finished. Train {scene.more_episodes} more, or Save run."
        done = seeing_finished(c.episodes_done, scene.more_episodes) if c.watching else done
        t.add(done, body, ACCENT, bold=True)
    if scene.show_q:
        _q_legend(panel, body, small, readout=scene.details_open or not scene.projector)
    if scene.details_open:
        if scene.projector:
            _goal_rates(panel, body, small)
        _details(panel, body, small)
    elif not scene.projector:  # on a projector the Details button says it
        t.add("Details (D): reward terms, moves, colours, what ε and p mean", small, TEXT_DIM)


def _diagnosis(panel, small: int) -> None:
    """Why the network alone fails its tests, in words, and the one-click fix (a button placed
    in the panel's flow; hidden while there is nothing to explain or it is scrolled away)."""
    scene, c, t = panel.scene, panel.scene.controller, panel.text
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
        panel.fix_placed = True
        if not button.visible:
            button.show()

    t.add_block(scene.button_height, place, gap_after=scene.game.px(4))


def _essentials_big(panel, body: int) -> None:
    """The projector's short form: one line each, at body size, for the back of the room."""
    g, c, t = panel.scene.game, panel.scene.controller, panel.text
    if c.watching:
        watching.goal_rate(panel, TRAIN_COLOUR, body, body, note=False)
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
    reason, reward = REASONS_SHORT.get(rec["reason"], rec["reason"]), fmt_whole(rec["reward"])
    label = f"last episode: {reason}"
    font = g.text.font(body)
    if font.size(f"{label}  {reward}")[0] > t.rect.width - 2 * t.pad:
        label = f"last: {reason}"  # one line at 2x in the narrow column
    t.add(label, body, colour, right=reward, right_colour=colour)


def _last_episode(panel, body: int, small: int) -> None:
    g, c, t = panel.scene.game, panel.scene.controller, panel.text
    rec = c.last_record
    if rec is None:
        t.add(_waiting(c, start_hint(c.watching)), body, TEXT_DIM, gap_after=g.px(4))
        return
    colour = GOOD if rec["reason"] == "goal" else BAD
    t.add("last episode's reward", body, right=fmt_whole(rec["reward"]), right_colour=colour)
    t.add(
        f"{REASONS.get(rec['reason'], rec['reason'])} after {rec['steps']} steps",
        small,
        colour,
        gap_after=g.px(4),
    )


def _goal_rates(panel, body: int, small: int) -> None:
    g, c, t = panel.scene.game, panel.scene.controller, panel.text
    if c.watching:  # every episode is the network alone: no separate test rate
        return watching.goal_rate(panel, TRAIN_COLOUR, body, small)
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
    t.add(note, small, TEXT_DIM, indent=g.px(8), gap_after=panel.scene.game.px(4))


def _details(panel, body: int, small: int) -> None:
    """The collapsible part: moves by source, the last step's reward terms (the live numbers
    first), then what ε, p and the reward mean and the colours (what may scroll)."""
    g, c, t = panel.scene.game, panel.scene.controller, panel.text
    t.add(
        f"step {c.run.env.steps} of this episode, {c.run.env_steps:,} steps in all",
        small,
        TEXT_DIM,
        gap_after=g.px(4),
    )
    _reward_terms(panel, body, small)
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
    t.add("episode reward, mean of the last 100", body, right="–" if mean is None else fmt_whole(mean))
    t.add(SEEING_EXPLAINED if c.watching else EPSILON_EXPLAINED, small, TEXT_DIM)
    if algorithm(c.algo).guided and not c.watching:
        t.add(P_EXPLAINED, small, TEXT_DIM, right=f"p {c.run.guidance_p:.2f}")
    t.add(reward_explained(c.config), small, TEXT_DIM, gap_after=g.px(4))
    t.add_swatches(
        [(colour, label) for label, colour in LEGEND]
        + [(TRAIL, "agent's path"), (ASTAR_PATH, "A* path"), (WAYPOINT, "patrol route")],
        small,
        gap_after=g.px(4),
    )
    t.add(f"letters on obstacles: {motion_legend()}", small, TEXT_DIM, gap_after=g.px(4))


def _reward_terms(panel, body: int, small: int) -> None:
    c, t, g = panel.scene.controller, panel.text, panel.scene.game
    last = c.last
    t.add(
        "reward of the last step (one move)",
        body,
        TEXT,
        bold=True,
        right="" if last is None else fmt_whole(last.reward),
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
        t.add(label, small, colour, right=fmt_whole(value), right_colour=colour, indent=g.px(10))


def _q_legend(panel, body: int, small: int, readout: bool = True) -> None:
    """The Q map's range and colour bar; with ``readout``, the pointed cell's eight values."""
    scene, c, t, g = panel.scene, panel.scene.controller, panel.text, panel.scene.game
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
