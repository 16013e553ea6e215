"""The train view of a pre-trained agent that only acts (``TrainController.watch``): what its
panel says in place of a training's heading and goal rates (its keys: ``keys.WATCH_KEYS``).

Nothing learns and nothing explores, so there is one goal rate (the network alone, which is
what a training's periodic test measures) and nothing to save, restart or set."""

from __future__ import annotations

from app.ui.text import fit_text
from app.ui.theme import ACCENT, TEXT, TEXT_DIM
from app.ui.wording import (
    SEEING_RATE,
    SEEING_RATE_NOTE,
    SEEING_RATE_SHORT,
    SEEING_SUBTITLE,
    SEEING_SUBTITLE_SHORT,
    SEEING_TITLES,
)


def heading(panel, width: int, speed: str, head: int, body: int, small: int) -> None:
    """The panel's first lines: what the agent is, that it does not train, the maze. The heading
    is the longest of ``SEEING_TITLES`` that fits, the line under it says what the heading
    leaves out; on a projector it is at body size with the speed at its right end, as a
    training's heading is."""
    scene, t, g = panel.scene, panel.text, panel.scene.game
    size = body if scene.projector else head
    font = g.text.font(size, True)
    room = width - (font.size(speed)[0] + g.px(12) if scene.projector else 0)
    title, prefix = next(
        ((title, prefix) for title, prefix in SEEING_TITLES if font.size(title)[0] <= room), SEEING_TITLES[-1]
    )
    title = fit_text(g.text, title, size, room, bold=True)
    t.add(
        title, size, ACCENT, bold=True, **({"right": speed, "right_colour": TEXT} if scene.projector else {})
    )
    # the projector's goal rate line names the network; its narrow column keeps what is left
    what = SEEING_SUBTITLE_SHORT if scene.projector else SEEING_SUBTITLE
    t.add(f"{prefix}{what}; on {scene.controller.maze.name}", small, TEXT_DIM)


def goal_rate(panel, colour, body: int, small: int, note: bool = True) -> None:
    """The one goal rate of a watched agent, in place of a training's training and test rates
    (in ``colour``, the goal plot's line)."""
    c, t, g = panel.scene.controller, panel.text, panel.scene.game
    rate = f"{c.goal_rate[-1]:.0f} %" if c.goal_rate else "–"
    font = g.text.font(body)
    room = t.rect.width - 2 * t.pad - font.size("100 %")[0] - t.pad  # as TextPanel.add measures
    label = SEEING_RATE if font.size(SEEING_RATE)[0] <= room else SEEING_RATE_SHORT  # one line
    t.add(label, body, colour, right=rate, right_colour=colour)
    if note:
        t.add(SEEING_RATE_NOTE, small, TEXT_DIM, indent=g.px(8), gap_after=g.px(4))


def plot_value(controller) -> str:
    """The goal plot's header value."""
    rate = f"{controller.goal_rate[-1]:.0f}" if controller.goal_rate else "–"
    return f"the network alone {rate}"
