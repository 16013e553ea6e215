"""The train scene's widgets, placed from measured text: a toolbar that wraps, then the maze
and the side panel (``Scene.split_main``)."""

from __future__ import annotations

import pygame
from pygame_gui.elements import UIHorizontalSlider

from agents.learning.algorithms import algorithm
from app.scenes.train.controller import SPEEDS
from app.scenes.train.panel import PLOT_COLUMN, TEXT_COLUMN
from app.ui.forms import WideDropDown
from app.ui.layout import FlowLayout
from app.ui.theme import SIZE_BODY
from app.ui.wording import PRESET_SWITCH, menu_choice, menu_options, preset_switch_target

#: The widest the speed label gets.
SPEED_LABEL_SAMPLE = "speed 1000/s"


def _preset_switch(scene, flow: FlowLayout) -> None:
    """The one-click switch between the paper's DDQNA and the classroom default (not for a
    family run, which has its own recipe, nor for a watched agent, which is what it was trained to be)."""
    if scene.family or scene.controller.watching:
        return
    target = preset_switch_target(scene.config)
    label, short, tip = PRESET_SWITCH[target]
    label = short if scene.projector else label
    scene.preset_button = scene.button(
        flow.next(scene.button_width(label)), label, lambda: scene.choose_algo(target), tooltip=tip
    )


def _run_buttons(scene, flow: FlowLayout) -> None:
    """Restart, Save run, Replay and Settings…: what a training has and a watched agent has not.
    On a projector the switch to the other preset takes Restart's place (R restarts, F1 says so):
    a fifth toolbar row would push the goal rates off the panel."""
    if scene.projector:
        _preset_switch(scene, flow)
    else:
        scene.button(
            flow.next(scene.button_width("Restart")),
            "Restart",
            scene.choose_algo_restart,
            tooltip="R (asks first)",
        )
    scene.button(
        flow.next(scene.button_width("Save run")), "Save run", scene.save_run, tooltip="Ctrl+S", primary=True
    )
    scene.button(
        flow.next(scene.button_width("Replay")), "Replay", scene.open_replay, tooltip="save and test the run"
    )
    scene.button(
        flow.next(scene.button_width("Settings…")),
        "Settings…",
        scene.open_settings,
        tooltip="episodes, ε decay, p, γ, learning rate, tests, maze family",
    )


def _main_areas(scene, top: int) -> tuple[pygame.Rect, pygame.Rect]:
    """(maze, panel) at 1x: a panel wide enough for the text and the plots' own column
    (``TrainPanel``) when the maze keeps at least 90 % of its size for it; else the text
    column alone, with the plots under it."""
    g = scene.game
    wide = g.px(TEXT_COLUMN + PLOT_COLUMN)
    maze, panel = scene.split_main(top, TEXT_COLUMN + PLOT_COLUMN, 280)
    if panel.width >= wide:
        return maze, panel
    short = wide - panel.width
    if maze.width - short >= 0.9 * min(maze.width, maze.height):
        panel = pygame.Rect(panel.x - short, panel.y, wide, panel.height)
        return pygame.Rect(maze.x, maze.y, maze.width - short, maze.height), panel
    return scene.split_main(top, TEXT_COLUMN, 280)


def build_train_widgets(scene) -> None:
    """Create every widget of ``scene`` (a ``TrainScene``) for the window size and UI scale."""
    g = scene.game
    flow, pad, bh = scene.toolbar()
    # a watched agent neither trains nor saves: no algorithm to choose, nothing to restart, save or set
    watching = scene.controller.watching
    scene.preset_button = scene.algo_menu = None
    if not watching:
        options = menu_options(scene.config)
        labels = [label for _, label in options]
        current = dict(options)[menu_choice(scene.config)]
        menu_w = max(g.text.font(g.px(16)).size(label)[0] for label in labels) + g.px(56)
        scene.algo_menu = scene.add(WideDropDown(labels, current, flow.next(menu_w), g.manager))
    if not scene.projector:
        _preset_switch(scene, flow)
    play_w = max(scene.button_width(label) for label in ("Play", "Pause", scene.more_label))
    scene.play_button = scene.button(flow.next(play_w), "Play", scene.play_pause, tooltip="Space")
    # On a projector the column is narrow and the numbers need the room: Step, End episode and
    # Trail stay on their keys (N, E, T; F1 lists them).
    if not scene.projector:
        scene.button(flow.next(scene.button_width("Step")), "Step", scene.single_step, tooltip="N")
        scene.button(
            flow.next(scene.button_width("End episode")), "End episode", scene.finish_episode, tooltip="E"
        )
    scene.toggle_buttons = {}
    toggles = (("astar", "A* path", "A"), ("q", "Q map", "Q"), ("trail", "Trail", "T"))
    for what, label, key in toggles[:2] if scene.projector else toggles:
        scene.toggle_buttons[what] = scene.button(
            flow.next(scene.button_width(label)), label, lambda x=what: scene.toggle(x), tooltip=key
        )
    if not watching:
        _run_buttons(scene, flow)
    # the fix for a failing greedy test: placed and shown by the panel when it has one to offer
    scene.fix_action = None
    scene.fix_button = scene.button(pygame.Rect(0, 0, 10, bh), "", scene.apply_fix)
    scene.fix_button.hide()
    scene.speed_slider = scene.speed_label_rect = None
    if scene.projector:
        scene.details_button = scene.button(
            flow.next(scene.button_width("Details")), "Details", scene.toggle_details, tooltip="D"
        )
        # no slider row on a projector: the panel's rows go to the numbers, the speed to two buttons
        # (the panel's first line shows it)
        for label, action, tip in (
            ("−", scene.slower, "slower (− key)"),
            ("+", scene.faster, "faster (+ key)"),
        ):
            scene.button(flow.next(scene.button_width(label)), label, action, tooltip=tip)
        top = flow.bottom + pad
        scene.maze_rect, scene.panel_rect = scene.split_main(top, 430, 280)
        scene.p_slider = scene.p_label_rect = None  # p is set in Settings… (one place)
        scene.panel_text_top = scene.panel_rect.y + g.px(4)
        return
    top = flow.bottom + pad
    scene.maze_rect, scene.panel_rect = _main_areas(scene, top)
    # the speed and p sliders head the side panel, so the toolbar keeps to two rows at 2x
    font = g.text.font(g.px(SIZE_BODY))
    inner = scene.panel_rect.inflate(-2 * g.px(8), 0)
    sliders = FlowLayout(pygame.Rect(inner.x, inner.y + g.px(8), inner.width, inner.height), bh, g.px(6))
    labels_w = font.size(SPEED_LABEL_SAMPLE)[0] + font.size("p 0.00")[0] + g.px(12)
    # both sliders on one row when they can be at least 70 px (1x) wide; else one row each
    slider_w = min(g.px(200), (inner.width - labels_w - 3 * g.px(6)) // 2)
    # and Details on their row too when they keep 120 px (1x) for it: a row more for the panel's text
    beside = (inner.width - labels_w - scene.button_width("Details") - 5 * g.px(6)) // 2
    if beside >= g.px(120):
        slider_w = min(slider_w, beside)
    if slider_w < g.px(70):
        slider_w = max(g.px(90), min(g.px(200), inner.width - font.size(SPEED_LABEL_SAMPLE)[0] - g.px(12)))
    scene.speed_label_rect, speed_rect = sliders.group([font.size(SPEED_LABEL_SAMPLE)[0] + g.px(6), slider_w])
    scene.speed_slider = scene.add(
        UIHorizontalSlider(
            speed_rect, scene.controller.speed_index, (0, len(SPEEDS) - 1), g.manager, click_increment=1
        )
    )
    scene.p_label_rect, p_rect = sliders.group([font.size("p 0.00")[0] + g.px(6), slider_w])
    scene.p_slider = scene.add(
        UIHorizontalSlider(p_rect, scene.run.guidance_p, (0.0, 1.0), g.manager, click_increment=0.05)
    )
    if not algorithm(scene.algo).guided or watching:  # p is 0 for a watched agent, and stays so
        scene.p_slider.disable()
    scene.details_button = scene.button(
        sliders.next(scene.button_width("Details")),
        "Details",
        scene.toggle_details,
        tooltip="D: reward terms, moves, colours",
    )
    scene.panel_text_top = sliders.bottom + g.px(4)
