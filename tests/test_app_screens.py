"""What each scene's user came for is on screen without scrolling, at 1x, 1.5x and 2x, in the
window the app really opens on a 1280x800 and a 1920x1080 screen; the panels scroll with the
wheel and say so without drawing their markers over each other; the window survives F11; the
replay's scrub bar jumps where its track is clicked; a long message wraps instead of being cut."""

from __future__ import annotations

import os

os.environ["SDL_VIDEODRIVER"] = "dummy"
os.environ["SDL_AUDIODRIVER"] = "dummy"

import pygame  # noqa: E402
import pytest  # noqa: E402
from test_app_layout import build_scenes, check_scene, frame  # noqa: E402
from test_app_scenes import click_at, post  # noqa: E402

from app.ui.wording import algo_short, run_title  # noqa: E402
from sim.generate import generate_maze  # noqa: E402

SCREENS = ((1280, 800), (1920, 1080))


def drawn(game) -> list[tuple[str, pygame.Rect]]:
    """(text, rect) of what the last frame drew inside the window, above the message line."""
    window = pygame.Rect(0, 0, game.size[0], game.content_bottom)
    return [(t, r) for t, r in game.text.record if t.strip() and window.contains(r)]


def starts(texts, *prefixes) -> bool:
    return any(t.startswith(p) for t, _ in texts for p in prefixes)


def editor_problems(game, scene, texts) -> list[str]:
    from app.scenes.editor.keys import TOOL_LABELS
    from app.scenes.editor.tools import MOTION_LABELS

    m, problems = scene.model, []
    if not starts(texts, "Valid: ", "Cannot be trained"):
        problems.append("the validity line")
    if not starts(texts, m.name):
        problems.append(f"the name {m.name!r}")
    if not starts(texts, f"{m.rows} x {m.cols}"):
        problems.append("the size")
    tool = scene.tool_buttons[scene.tool]
    window = pygame.Rect(0, 0, game.size[0], game.content_bottom)
    if not (tool.visible and window.contains(tool.rect) and tool.text == TOOL_LABELS[scene.tool]):
        problems.append("the tool's button")
    if not tool.is_selected:
        problems.append("the tool's button is not shown selected")
    menu = scene.motion_menu
    if not window.contains(menu.rect) or menu.selected_option[0] != MOTION_LABELS[scene.motion]:
        problems.append("the obstacle motion menu")
    return problems


def train_problems(game, scene, texts) -> list[str]:
    problems = []
    for what, prefixes in (
        ("the episode", ("episode ",)),
        ("ε", ("ε ",)),
        ("the training goal rate", ("training",)),
        ("the test goal rate", ("test",)),
        ("the last episode", ("last episode", "last: ")),
    ):
        if not starts(texts, *prefixes):
            problems.append(what)
    return problems


def replay_problems(game, scene, texts) -> list[str]:
    problems = []
    if not starts(texts, "test goal rate"):
        problems.append("the test goal rate")
    if not starts(texts, f"episode {scene.selected + 1}: "):
        problems.append("the selected episode's end")
    panel = " ".join(t for t, r in texts if scene.panel_rect.contains(r))
    # the train view's name for the run; on a projector, when that is too long for one line, the
    # algorithm's short name
    full = f"{run_title(scene.run.config, short=scene.projector)} on {scene.maze.name}"
    short = f"{algo_short(scene.run.algo)} on {scene.maze.name}"
    if full not in panel and not (scene.projector and short in panel):
        problems.append("the whole title")
    table = scene.table
    inner = table.rect.height - 2 * table.shadow_width - 2
    rows = inner // table.list_item_height
    if inner % table.list_item_height or rows < min(3, len(scene.episodes)):
        problems.append(f"the list shows {inner / table.list_item_height:.2f} rows")
    font = game.text.font(game.px(16))
    room = table.rect.width - game.px(30)
    cut = [row for row in scene.table_items if font.size(row)[0] > room]
    if cut:
        problems.append(f"list rows cut: {cut[:2]}")
    return problems


def menu_problems(game, scene, texts) -> list[str]:
    window = pygame.Rect(0, 0, game.size[0], game.content_bottom)
    labels = {getattr(w, "text", None) for w in scene._widgets if w.visible and window.contains(w.rect)}
    wanted = {"New random maze", "Blank maze", "Open maze…", "Open run…", "Full screen", "Quit"}
    return [f"the button {label!r}" for label in sorted(wanted - labels)]


CHECKS = {
    "menu": menu_problems,
    "editor": editor_problems,
    "train": train_problems,
    "replay": replay_problems,
}


@pytest.mark.parametrize("screen", SCREENS, ids=["1280x800", "1920x1080"])
def test_every_scene_shows_what_its_user_came_for_at_every_scale(tmp_path, screen):
    import torch

    from app.commands.gui import window_size_for
    from app.core.game import Game

    torch.set_num_threads(1)
    game = Game(size=window_size_for(screen), autosave_dir=None)
    game.mazes_dir = tmp_path
    problems: list[str] = []
    try:
        scenes = build_scenes(game, tmp_path, quick=True)
        scenes["train"].show_q = False
        scenes["train"].hover = None
        for name in ("menu", "editor", "train", "replay"):
            game.push(scenes[name])
            game.apply_pending()
            for scale in (1.0, 1.5, 2.0):
                game.set_ui_scale(scale)
                frame(game)
                where = f"{name} at {scale:g}x on a {screen[0]}x{screen[1]} screen ({game.size[0]}x{game.size[1]})"
                texts = drawn(game)
                problems += [f"{where}: {p} not on screen" for p in CHECKS[name](game, game.scene, texts)]
                problems += check_scene(game, where)
            game.set_ui_scale(1.0)
        assert not problems, "\n".join(problems[:30]) + f"\n({len(problems)} problems)"
    finally:
        game.text.record = None
        game.shutdown()


def wheel(game, pos, dy: int, frames: int = 1) -> None:
    """The pointer at ``pos`` and one wheel notch (``dy`` > 0: up)."""
    pygame.mouse.set_pos(pos)
    post(pygame.MOUSEMOTION, pos=pos, rel=(0, 0), buttons=(0, 0, 0))
    post(pygame.MOUSEWHEEL, x=0, y=dy, flipped=False, precise_x=0.0, precise_y=float(dy))
    game.text.record = []
    game.run_frames(frames)


def test_every_scrollable_panel_scrolls_with_the_wheel_and_its_markers_never_overlap(tmp_path):
    import torch

    from app.core.game import Game

    torch.set_num_threads(1)
    game = Game(size=(1280, 736), autosave_dir=None)
    game.mazes_dir = tmp_path
    try:
        scenes = build_scenes(game, tmp_path, quick=True)
        game.set_ui_scale(2.0)
        for name, panel_of in (
            ("editor", lambda s: s.panel),
            ("replay", lambda s: s.panel),
            ("train", lambda s: s.panel.text),
        ):
            scene = scenes[name]
            if name == "train":
                scene.show_details = True  # at 2x the details scroll below the numbers
            game.push(scene)
            game.apply_pending()
            frame(game)
            panel = panel_of(scene)
            assert panel.hidden_below > 0, f"{name}: nothing to scroll, the test says nothing"
            first_hidden = panel.hidden_below
            seen = []
            for _ in range(40):
                wheel(game, panel.rect.center, -1)
                texts = [(t, r) for t, r in game.text.record if panel.rect.contains(r)]
                seen.append((panel.hidden_above, panel.hidden_below))
                for i, (ta, ra) in enumerate(texts):
                    for tb, rb in texts[i + 1 :]:
                        assert not ra.colliderect(rb), f"{name}: {ta!r} {ra} over {tb!r} {rb}"
                if not panel.hidden_below:
                    break
            assert panel.hidden_above > 0 and panel.hidden_below < first_hidden, f"{name}: {seen}"
            wheel(game, panel.rect.center, 40)
            assert panel.hidden_above == 0, f"{name}: the wheel up does not scroll back"
            if name == "train":
                scene.show_details = None
    finally:
        game.text.record = None
        game.shutdown()


def test_a_panel_too_short_for_two_markers_shows_one():
    from app.ui.panel import TextPanel
    from app.ui.text import TextCache

    pygame.font.init()
    text = TextCache()
    panel = TextPanel(text, 4)
    line_h = text.font(20).get_linesize()
    surface = pygame.Surface((400, 400))
    for height in (2 * line_h + 8, 3 * line_h + 8, 4 * line_h + 8):
        panel.begin(pygame.Rect(0, 0, 300, height))
        for i in range(12):
            panel.add(f"line {i}", 20)
        panel.scroll = 5
        text.record = []
        panel.draw(surface)
        rects = [r for _, r in text.record]
        assert all(not a.colliderect(b) for i, a in enumerate(rects) for b in rects[i + 1 :]), text.record
        markers = [t for t, _ in text.record if "more line" in t]
        assert markers and all(rect.bottom <= height for rect in rects), text.record
        shown = [t for t, _ in text.record if t.startswith("line ")]
        assert len(shown) >= 1 and panel.hidden_above + len(shown) + panel.hidden_below == 12
    # scrolled to the end, the last page is full (no scrolling into empty space)
    panel.begin(pygame.Rect(0, 0, 300, 5 * line_h + 8))
    for i in range(12):
        panel.add(f"line {i}", 20)
    panel.scroll = 99
    panel.draw(surface)
    assert panel.hidden_below == 0 and panel.hidden_above == 12 - 4


def test_f11_and_back_leaves_the_window_fitting_the_screen():
    from app.core.game import Game
    from app.core.window import SCREEN_MARGIN_Y, desktop_size

    game = Game(size=(1280, 736), autosave_dir=None)
    try:
        desk = desktop_size()  # the dummy driver's screen: 1024 x 768
        assert desk is not None and desk[0] < 1280
        game.toggle_fullscreen()
        game.run_frames(1)
        assert game.fullscreen
        game.toggle_fullscreen()
        game.run_frames(1)
        width, height = game.size
        assert not game.fullscreen
        assert width <= desk[0] and height <= desk[1] - SCREEN_MARGIN_Y, game.size
        assert game.scene is None or game.scene.panel_rect.bottom <= game.content_bottom
    finally:
        game.shutdown()


def test_no_tooltip_under_a_pointer_that_has_not_moved_since_start(monkeypatch):
    from app.core.game import Game
    from app.scenes.menu import MenuScene

    game = Game(size=(1280, 736), autosave_dir=None)
    try:
        game.push(MenuScene(game))
        game.run_frames(1)
        full = next(w for w in game.scene._widgets if getattr(w, "text", "") == "Full screen")
        # the pointer rests where the window opened under it, on "Full screen"
        monkeypatch.setattr(pygame.mouse, "get_pos", lambda: full.rect.center)
        game.run_frames(120)  # two seconds, twice the tooltip's delay
        assert full.tool_tip is None
        moved = (full.rect.centerx + 3, full.rect.centery)
        monkeypatch.setattr(pygame.mouse, "get_pos", lambda: moved)
        game.run_frames(120)
        assert full.tool_tip is not None  # a pointer moved onto a button gets its tooltip
    finally:
        game.shutdown()


def test_a_click_on_the_scrub_track_jumps_there(tmp_path):
    import torch

    from app.core.game import Game

    torch.set_num_threads(1)
    game = Game(size=(1280, 736), autosave_dir=None)
    game.mazes_dir = tmp_path
    try:
        replay = build_scenes(game, tmp_path, quick=True)["replay"]
        game.push(replay)
        game.run_frames(2)
        replay.playing = False
        replay.seek(0)
        scrub = replay.scrub
        left, right = scrub.left_button.rect.right, scrub.right_button.rect.left
        x = left + int(0.75 * (right - left))
        click_at(game, (x, scrub.rect.centery))
        last = replay.length - 1
        assert abs(replay.t - 0.75 * last) <= 0.05 * last + 1, (replay.t, last)
        assert not replay.playing
        click_at(game, (left + 2, scrub.rect.centery))
        assert replay.t <= 0.05 * last + 1
    finally:
        game.shutdown()


def test_a_long_error_wraps_on_the_message_line_instead_of_being_cut():
    from app.core.game import Game
    from app.core.overlays import message_lines

    game = Game(size=(800, 560), autosave_dir=None)
    try:
        text = (
            "cannot open saves/runs/random-12x12-s277704__ddqna__0__20261223-161932/model.pt: the file is "
            "damaged (unexpected end of data); train again or pick another run"
        )
        lines = message_lines(game.canvas, text)
        assert len(lines) > 1 and " ".join(lines) == text
        width = game.size[0]
        assert all(game.text.font(game.px(18)).size(line)[0] <= width for line in lines)
        game.notify(text, error=True)
        game.run_frames(1)  # drawn without an error
    finally:
        game.shutdown()


def test_at_2x_the_editor_keeps_its_rare_buttons_behind_more(tmp_path):
    from test_app_scenes import button_with_text, click

    from app.core.game import Game
    from app.scenes.editor import EditorScene

    game = Game(size=(1280, 736), ui_scale=2.0, autosave_dir=None)
    game.mazes_dir = tmp_path
    try:
        editor = EditorScene(game, generate_maze(12, 12, n_dynamic=1, seed=277704))
        game.push(editor)
        game.run_frames(2)
        rows = {w.rect.y for w in editor._widgets if w.rect.bottom <= editor.panel_rect.y}
        assert len(rows) == 2  # the toolbar's two rows above the panel
        click(game, button_with_text(editor, "More…"), frames=2)
        assert [b.text for b in game.modal.buttons] == ["Test run…", "Train after…", "Seeing agent", "Cancel"]
        # behind More… no tooltip can be hovered: the question says what each button does
        assert "Seeing agent (W): run the pre-trained seeing agent" in game.modal.message
        assert "Train after…: train this maze after a saved run" in game.modal.message
        click(game, game.modal.button_labelled("Test run…"), frames=2)
        assert game.modal is None and game.dialog is not None  # the run's folder is asked for
    finally:
        game.shutdown()


@pytest.mark.parametrize("screen", SCREENS, ids=["1280x800", "1920x1080"])
def test_at_1x_live_training_keeps_the_q_values_and_reward_terms_in_view(tmp_path, screen):
    import torch

    from agents.learning.config import AgentConfig
    from app.commands.gui import window_size_for
    from app.core.game import Game
    from app.scenes.train import TrainScene
    from app.scenes.train.readout import TERM_LABELS

    torch.set_num_threads(1)
    game = Game(size=window_size_for(screen), autosave_dir=None)
    try:
        maze = generate_maze(12, 12, n_dynamic=1, seed=277704)
        config = AgentConfig.for_algo("ddqna", episodes=50, hidden=16, batch_size=8, learning_starts=16)
        train = TrainScene(game, maze, config=config)
        game.push(train)
        game.run_frames(1)
        while train.run.episode < 1:  # one episode ended (its reward is shown), the next one running
            train.step_once()
        for _ in range(3):
            train.step_once()
        train.show_q = True
        train.controller.q_table()
        train.hover = (1, 1)
        frame(game)
        texts = drawn(game)
        assert train.details_open and train.panel.split
        assert not train_problems(game, train, texts)
        panel = train.panel.text
        labels = [label.split("(")[0] for _, label in TERM_LABELS[:4]]  # move, closer, nearer, revisit (…)
        for wanted in ("reward of the last step", "row 2, column 2: greedy move", *labels):
            assert starts(texts, wanted), f"{wanted!r} is not on screen"
        # what scrolls is what comes after the reward terms: the explanations and the colours
        last_term = max(i for i, line in enumerate(panel.lines) if line.text.startswith(tuple(labels)))
        assert len(panel.lines) - panel.hidden_below > last_term
    finally:
        game.text.record = None
        game.shutdown()


def test_at_2x_a_maze_that_cannot_be_trained_still_shows_why_its_name_and_size():
    from app.commands.gui import window_size_for
    from app.core.game import Game
    from app.scenes.editor import EditorScene

    game = Game(size=window_size_for((1280, 800)), ui_scale=2.0, autosave_dir=None)
    try:
        editor = EditorScene(game, generate_maze(12, 12, n_dynamic=1, seed=277704))
        game.push(editor)
        game.run_frames(1)
        r, c = editor.model.goal
        for cell in [(r + dr, c + dc) for dr in (-1, 0, 1) for dc in (-1, 0, 1) if dr or dc]:
            if 0 <= cell[0] < 12 and 0 <= cell[1] < 12:
                editor.model.paint_wall(cell)  # the goal walled in
        editor._changed()
        frame(game)
        assert editor.status_problem
        problems = editor_problems(game, editor, drawn(game))
        assert not problems, problems
        assert starts(drawn(game), "Cannot be trained: the goal")  # the maze's name is not repeated
    finally:
        game.text.record = None
        game.shutdown()
