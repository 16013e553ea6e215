"""Layout at every scale: every scene, modal and the file dialog, at 1x, 1.5x and 2x, in windows
from the minimum size to 1920x1080. Checked from the widgets' own rects and the rendered
text sizes: nothing overlaps, everything is inside the window, no label is clipped."""

from __future__ import annotations

import os

os.environ["SDL_VIDEODRIVER"] = "dummy"
os.environ["SDL_AUDIODRIVER"] = "dummy"

import pygame  # noqa: E402
import pytest  # noqa: E402
from pygame_gui.elements import UIButton, UIHorizontalSlider, UILabel, UISelectionList, UITextEntryLine  # noqa: E402

from agents.learning.config import AgentConfig  # noqa: E402
from sim.generate import generate_maze  # noqa: E402

SCALES = (1.0, 1.5, 2.0)
BIG_SIZES = ((1280, 800), (1600, 1000), (1920, 1080))
#: A UI element's border and text padding: text must fit inside the rect less this on each side.
INSET = 2


def sizes(scale: float) -> list[tuple[int, int]]:
    """The four window sizes tested at ``scale``: its minimum, then three common ones."""
    from app.core.window import MIN_WINDOW

    return [MIN_WINDOW[scale], *BIG_SIZES]


def text_of(element) -> str | None:
    """The one line of text an element shows, if it shows one."""
    if isinstance(element, UIButton):
        from pygame_gui.core.utility import translate

        return translate(element.text)
    if isinstance(element, UILabel):
        return element.text
    if hasattr(element, "selected_option"):
        return element.selected_option[0]
    return None


def check_element(game, element, bounds: pygame.Rect, where: str, problems: list[str]) -> None:
    """``element`` lies in ``bounds`` and shows its text unclipped."""
    rect = element.rect
    if not bounds.contains(rect):
        problems.append(f"{where}: {type(element).__name__} {text_of(element)!r} {rect} outside {bounds}")
    font = game.text.font(game.px(16))
    text = text_of(element)
    if text:
        w, h = font.size(text)
        if w > rect.width - 2 * INSET or font.get_linesize() > rect.height:
            problems.append(f"{where}: {text!r} ({w}x{h}) clipped in {rect}")
    if isinstance(element, UITextEntryLine) and font.get_linesize() > rect.height:
        problems.append(f"{where}: entry {rect} shorter than its text")
    if isinstance(element, UISelectionList) and element.list_item_height < font.get_linesize():
        problems.append(
            f"{where}: list rows of {element.list_item_height} px clip {font.get_linesize()} px text"
        )


def _widget_problems(game, widgets, window, where: str) -> list[str]:
    """Each widget inside the window and off the message line, none over another."""
    problems: list[str] = []
    for widget in widgets:
        check_element(game, widget, window, where, problems)
        if widget.rect.bottom > game.content_bottom:
            problems.append(f"{where}: {text_of(widget)!r} {widget.rect} on the message line")
    for i, a in enumerate(widgets):
        for b in widgets[i + 1 :]:
            if a.rect.colliderect(b.rect):
                problems.append(f"{where}: {text_of(a)!r} {a.rect} overlaps {text_of(b)!r} {b.rect}")
    return problems


def _text_problems(game, texts, widgets, window, where: str) -> list[str]:
    """Each drawn text inside the window, off the message line, under no widget and no other text."""
    problems: list[str] = []
    for text, rect in texts:
        if not window.contains(rect) or rect.bottom > game.content_bottom:
            problems.append(f"{where}: text {text!r} {rect} outside the window or on the message line")
        for widget in widgets:
            if rect.colliderect(widget.rect):
                problems.append(f"{where}: text {text!r} {rect} under {text_of(widget)!r} {widget.rect}")
    for i, (ta, ra) in enumerate(texts):
        for tb, rb in texts[i + 1 :]:
            if ra.colliderect(rb):
                problems.append(f"{where}: text {ta!r} {ra} overlaps {tb!r} {rb}")
    return problems


def _maze_area_problems(game, scene, texts, widgets, window, where: str) -> list[str]:
    """The panel inside the window; the maze area clear of the panel, the widgets, the message
    line and every text, and the grid inside its area."""
    panel = scene.panel_rect
    problems: list[str] = []
    if not window.contains(panel) or panel.bottom > game.content_bottom:
        problems.append(f"{where}: panel {panel} outside the window or over the message line")
    maze = scene.maze_rect
    if (
        maze.colliderect(panel)
        or any(maze.colliderect(w.rect) for w in widgets)
        or maze.bottom > game.content_bottom
    ):
        problems.append(f"{where}: maze area {maze} overlaps the panel, a widget or the message line")
    if not maze.contains(scene.viewport.rect):
        problems.append(f"{where}: the grid {scene.viewport.rect} leaves its area {maze}")
    problems.extend(f"{where}: text {text!r} over the maze" for text, rect in texts if rect.colliderect(maze))
    return problems


def check_scene(game, where: str) -> list[str]:
    """Every problem of the frame just drawn: widgets, drawn text, the maze area."""
    scene = game.scene
    window = pygame.Rect((0, 0), game.size)
    widgets = [w for w in scene._widgets if w.visible and w.alive()]
    texts = [(t, r) for t, r in game.text.record if t.strip() and r.width > 0]
    problems = _widget_problems(game, widgets, window, where)
    problems += _text_problems(game, texts, widgets, window, where)
    if getattr(scene, "panel_rect", None) is not None:
        problems += _maze_area_problems(game, scene, texts, widgets, window, where)
    return problems


def check_window(game, window, where: str) -> list[str]:
    """A modal window, a form or the file dialog: inside the app window, its parts inside it, texts unclipped."""
    problems: list[str] = []
    screen = pygame.Rect(0, 0, game.size[0], game.content_bottom)
    if not screen.contains(window.rect):
        problems.append(f"{where}: window {window.rect} outside {screen}")
    box = getattr(window, "text_block", None)  # a ChoiceDialog's message
    if box is not None and box.scroll_bar is not None:
        problems.append(f"{where}: the message box needs a scroll bar ({box.rect})")
    inside = window.get_container().get_rect()
    parts = [e for e in window.get_container().elements if e.visible]
    for part in parts:
        check_element(game, part, inside, where, problems)
    solid = [
        p
        for p in parts
        if isinstance(p, (UIButton, UITextEntryLine, UILabel, UIHorizontalSlider))
        or hasattr(p, "selected_option")
    ]
    for i, a in enumerate(solid):
        for b in solid[i + 1 :]:
            if a.rect.colliderect(b.rect):
                problems.append(f"{where}: {text_of(a)!r} {a.rect} overlaps {text_of(b)!r} {b.rect}")
    return problems


def frame(game) -> None:
    """Draw one frame, recording the text it draws."""
    game.text.record = []
    game.run_frames(1)


def build_scenes(game, tmp_path, quick: bool = False):
    """The four scenes, each in a state with its longest texts (a finished run, episodes to replay);
    ``quick``: episodes of at most 60 steps and 3 greedy test episodes (the same texts, sooner)."""
    from app.scenes.editor import EditorScene
    from app.scenes.menu import MenuScene
    from app.scenes.replay import ReplayScene
    from app.scenes.train import TrainScene

    maze = generate_maze(12, 12, n_dynamic=1, seed=277704)
    extra = {"max_steps": 60} if quick else {}
    config = AgentConfig.for_algo("ddqna", episodes=3, hidden=16, batch_size=8, learning_starts=16, **extra)
    train = TrainScene(game, maze, config=config)
    controller = train.controller
    controller.eval_every = 1
    controller.eval_episodes = 3 if quick else controller.eval_episodes
    controller.restart(config=config)
    while not controller.finished:
        controller.step_once()
    controller.finish_evaluation()
    train.show_q = True
    controller.q_table()
    train.hover = (1, 1)
    out = controller.save_run(tmp_path)
    replay = ReplayScene(game, out)
    replay.n_episodes = "3"
    replay.run_tests()
    replay.wait_for_tests()
    editor = EditorScene(game, maze)
    editor.selected = next(iter(editor.model.obstacles))
    return {"menu": MenuScene(game), "editor": editor, "train": train, "replay": replay}


def modals(game):
    """(name, open it) for every kind of window the app opens."""
    train = game.find_scene("train")
    editor = game.find_scene("editor")
    return [
        (
            "question",
            lambda: game.ask(
                "The training (ddqna on random-12x12-s277704, 2000 episodes) is not saved. Restart starts a "
                "new run from episode 1: save this one first, or discard it?",
                [("Save run", None), ("Discard run", None), ("Cancel", None)],
            ),
        ),
        (
            "message",
            lambda: game.show_message(
                "saves/runs/x: the run was trained on a 10x10 maze with position observations; "
                "it cannot drive a 12x12 maze",
                title="Cannot test this run",
            ),
        ),
        (
            "restore",
            lambda: game.ask(
                "The app stopped while you were working. Restore the maze you were editing: "
                "random-12x12-s277704, 12 x 12 (autosaved 2026-12-18 14:32), and continue the training in "
                "progress: DDQNA classroom on random-12x12-s277704: 1480 of 2000 episodes done, ε 0.033, 35172 steps "
                "(autosaved 2026-12-18 14:32)?",
                [
                    ("Restore both", None),
                    ("Only the maze", None),
                    ("Only the training", None),
                    ("Neither", None),
                ],
            ),
        ),
        ("settings", train.open_settings if train else None),
        ("generate", editor.open_generate if editor else None),
        (
            "file dialog",
            lambda: game.open_file_dialog(
                "Open a maze (.yaml)", lambda p: None, initial=game.mazes_dir, suffixes={".yaml", ".yml"}
            ),
        ),
    ]


@pytest.mark.slow
def test_every_scene_and_window_fits_at_every_scale_and_size(tmp_path):
    import torch

    from app.core.game import Game

    torch.set_num_threads(1)
    game = Game(size=(1280, 800), autosave_dir=None)
    game.mazes_dir = tmp_path
    (tmp_path / "random-12x12-s277704-with-a-long-file-name.yaml").write_text("x")
    problems: list[str] = []
    try:
        scenes = build_scenes(game, tmp_path)
        for name in ("menu", "editor", "train", "replay"):
            game.push(scenes[name])
            game.apply_pending()
            for scale in SCALES:
                game.set_ui_scale(scale) if scale != game.ui_scale else None
                for size in sizes(scale):
                    game.resized(size)
                    frame(game)
                    where = f"{name} at {scale:g}x {size[0]}x{size[1]}"
                    assert game.size == size, where
                    problems += check_scene(game, where)
                    if name in ("editor", "train") and scale == 2.0 and size == (1280, 800):
                        height = game.scene.viewport.rect.height
                        if height < 0.6 * size[1]:
                            problems.append(
                                f"{where}: the maze is {height} px high, under 60 % of the window"
                            )
                    if name == "menu" or name in ("editor", "train"):
                        for label, open_it in modals(game):
                            if open_it is None or (
                                name != "menu" and label in ("question", "message", "restore", "file dialog")
                            ):
                                continue
                            open_it()
                            game.run_frames(1)
                            window = game.modal or (game.windows[-1] if game.windows else None) or game.dialog
                            problems += check_window(game, window, f"{label} over {where}")
                            if game.modal:
                                game.modal.kill()
                                game.run_frames(1)
                            game.close_dialog()
                            game.run_frames(1)
            game.set_ui_scale(1.0)
        assert not problems, "\n".join(problems[:40]) + f"\n({len(problems)} problems)"
    finally:
        game.text.record = None
        game.shutdown()


def test_the_window_is_held_at_the_minimum_size():
    from app.core.game import Game
    from app.core.window import MIN_WINDOW

    game = Game(size=(400, 300), autosave_dir=None)
    try:
        assert game.size == MIN_WINDOW[1.0]
        game.resized((300, 200))
        assert game.size == MIN_WINDOW[1.0]
        game.set_ui_scale(2.0)
        assert game.size[0] >= MIN_WINDOW[2.0][0] and game.size[1] >= MIN_WINDOW[2.0][1]
    finally:
        game.shutdown()


def test_an_open_drop_down_is_as_wide_as_its_button():
    from app.core.game import Game
    from app.ui.forms import WideDropDown

    game = Game(size=(1280, 800), autosave_dir=None)
    try:
        menu = WideDropDown(
            ["ddqna", "ddqn-star", "ddqn"], "ddqna", pygame.Rect(100, 100, 180, 36), game.manager
        )
        game.run_frames(1)
        menu.menu_states["expanded"].start()
        menu.current_state = menu.menu_states["expanded"]
        options = menu.menu_states["expanded"].options_selection_list
        assert options.rect.width == menu.rect.width
    finally:
        game.shutdown()


def test_messages_sit_below_the_layout():
    from app.core.game import Game
    from app.scenes.replay import ReplayScene  # noqa: F401  (the scene registry imports it by name)

    game = Game(size=(1280, 800), autosave_dir=None)
    try:
        scene = game.open_scene("editor")
        game.run_frames(2)
        assert (
            scene.maze_rect.bottom <= game.content_bottom and scene.panel_rect.bottom <= game.content_bottom
        )
        assert game.content_bottom == game.size[1] - game.status_height
    finally:
        game.shutdown()


def check_help(game, where: str) -> list[str]:
    """Every page of the F1 help: inside the window, no piece over another or over the footer, and
    every key of the help on one of the pages (nothing cut off)."""
    from app.core.help import help_pages, help_sections

    window = pygame.Rect(0, 0, game.size[0], game.content_bottom)
    pages = help_pages(game.canvas, help_sections(game.scene))
    problems = []
    if game.help_drawn.pieces != pages[0].pieces:
        problems.append(f"{where}: the help drawn is not its first page")
    for layout in pages:
        page = f"{where} help page {layout.page + 1}/{layout.pages}"
        if not window.contains(layout.box):
            problems.append(f"{page}: {layout.box} outside {window}")
        rects = [rect for *_, rect in layout.pieces]
        for i, (text, *_rest, rect) in enumerate(layout.pieces):
            if not layout.box.contains(rect):
                problems.append(f"{page}: text {text!r} {rect} outside its box {layout.box}")
            if rect.colliderect(layout.footer):
                problems.append(f"{page}: text {text!r} {rect} under the footer {layout.footer}")
            if any(rect.colliderect(other) for other in rects[i + 1 :]):
                problems.append(f"{page}: text {text!r} {rect} overlaps another")
        if not layout.box.contains(layout.footer):
            problems.append(f"{page}: the footer {layout.footer} outside its box")
    shown = [text for layout in pages for text, *_ in layout.pieces]
    for heading, entries in help_sections(game.scene):
        for key, sentence in [(heading, heading)] + entries:
            last_word = sentence.split()[-1]
            if not any(t.startswith(key.split()[0]) for t in shown) or not any(
                t.endswith(last_word) for t in shown
            ):
                problems.append(f"{where}: the help lost {key!r}")
    return problems


#: What a class watches in the train view: always on screen, never behind a scroll.
ESSENTIALS = ("episode ", "training goal rate", "test goal rate", "ε ", ("last episode: ", "last: "))


@pytest.mark.parametrize("scale", [1.5, 2.0])
def test_projector_layout_shows_the_maze_large_and_the_numbers_that_matter(tmp_path, scale):
    import torch

    from app.commands.gui import window_size_for
    from app.core.game import Game

    torch.set_num_threads(1)
    # the window the app opens on a 1280 x 800 screen (its title bar and the desktop's panels
    # take some height), not the whole screen
    game = Game(size=window_size_for((1280, 800)), ui_scale=scale, autosave_dir=None)
    game.mazes_dir = tmp_path
    problems: list[str] = []
    try:
        scenes = build_scenes(game, tmp_path)
        scenes["train"].show_q = False
        scenes["train"].hover = None
        for name in ("menu", "editor", "train", "replay"):
            game.push(scenes[name])
            game.apply_pending()
            frame(game)
            where = f"{name} at {scale:g}x 1280x800"
            problems += check_scene(game, where)
            if name != "menu":
                side = game.scene.viewport.rect.height
                room = game.content_bottom - 2 * game.px(8)
                if side < 0.9 * room:
                    problems.append(f"{where}: the maze is {side} px high of {room} px")
            if name == "train":
                panel = game.scene.panel.text
                drawn = [t for t, _ in game.text.record]
                # what does not fit (the explanation of a failing test) scrolls, after these
                if panel.hidden_above:
                    problems.append(f"{where}: the panel starts scrolled ({panel.hidden_above} lines above)")
                for essential in ESSENTIALS:
                    if not any(t.startswith(essential) for t in drawn):
                        problems.append(f"{where}: {essential!r} is not on screen")
                # the Play button's short "Train on" alone did not tell a class the run had ended
                if game.scene.controller.finished and "finished" not in drawn:
                    problems.append(f"{where}: a finished run does not say so")
            game.help_visible = True
            game.run_frames(1)
            problems += check_help(game, where)
            game.help_visible = False
        assert not problems, "\n".join(problems[:40]) + f"\n({len(problems)} problems)"
    finally:
        game.text.record = None
        game.shutdown()


def test_the_first_window_fits_the_screen():
    from app.commands.gui import window_size_for

    assert window_size_for((1920, 1080)) == (1280, 800)
    width, height = window_size_for((1280, 800))
    assert width <= 1280 and height <= 800 - 48  # room for a title bar
    assert window_size_for(None) == (1280, 800)
