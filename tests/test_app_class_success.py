"""A class that succeeds, the GUI half, by posted events under SDL's dummy driver:
no silent loss (Open…, Save… over a shipped maze, quitting), an obstacle menu that keeps mazes
valid, one letter per meaning."""

from __future__ import annotations

import pygame
import pytest
from test_app_autosave import FakeClock, new_game
from test_app_scenes import (  # noqa: F401  (the game fixture)
    PAPER,
    button_with_text,
    centre,
    click,
    click_at,
    drag,
    game,
    open_scene,
    pick_in_dialog,
    post,
    press,
)

from agents.learning.config import AgentConfig
from sim.maze import Maze

SMALL = {"hidden": 16, "batch_size": 8, "learning_starts": 16}


def editor(game, maze=None, path=None):
    from app.scenes.editor import EditorScene

    return open_scene(game, EditorScene(game, maze, path))


def train_scene(game, episodes: int = 2000):
    from app.scenes.train import TrainScene

    config = AgentConfig.for_algo("ddqna", episodes=episodes, **SMALL)
    return open_scene(game, TrainScene(game, Maze.load(PAPER / "env-01.yaml"), config=config))


@pytest.fixture
def games(tmp_path):
    """``games()`` is a new start of the app autosaving to ``tmp_path/autosave`` (fake clock)."""
    clock, started = FakeClock(), []

    def start():
        g = new_game(tmp_path, clock)
        started.append(g)
        return g

    yield start
    for g in started:
        if g.scenes:
            g.shutdown()


def free_cell(scene):
    """A cell of the editor's maze a wall can go on (not the start, goal or an obstacle)."""
    m = scene.model
    return next((r, c) for r in range(m.rows) for c in range(m.cols) if m.free((r, c)) and not m.walls[r, c])


# ---------------------------------------------------------------------- 1. no silent loss
def test_open_asks_before_dropping_unsaved_edits(game):
    scene = editor(game)
    click(game, button_with_text(scene, "Open…"))
    assert game.modal is None and game.dialog is not None  # a fresh blank grid: nothing to lose
    press(game, pygame.K_ESCAPE)
    drag(game, [centre(scene, (3, 1)), centre(scene, (3, 5))])
    walls = scene.model.walls.copy()
    click(game, button_with_text(scene, "Open…"))
    assert game.dialog is None and game.modal is not None
    assert [b.text for b in game.modal.buttons] == ["Save…", "Discard changes", "Cancel"]
    click(game, game.modal.button_labelled("Cancel"), frames=2)
    assert game.dialog is None and (scene.model.walls == walls).all()
    # Save… first: the save dialog, then the open dialog
    press(game, pygame.K_o, pygame.KMOD_CTRL, frames=2)
    click(game, game.modal.button_labelled("Save…"), frames=2)
    assert game.dialog is not None and "Save" in game.dialog.window_display_title
    mine = game.mazes_dir / "mine.yaml"
    game.dialog.current_file_path = mine
    game.dialog.file_path_text_line.set_text(str(mine))
    game.dialog.ok_button.enable()
    click(game, game.dialog.ok_button, frames=3)
    assert mine.is_file() and (Maze.load(mine).walls == walls).all()
    assert game.dialog is not None and "Open" in game.dialog.window_display_title
    pick_in_dialog(game, PAPER / "env-02.yaml")
    assert scene.model.name == "env-02" and not scene.has_unsaved_edits()
    # Discard changes: straight to the open dialog
    cell = free_cell(scene)
    drag(game, [centre(scene, cell), centre(scene, cell)])
    assert scene.has_unsaved_edits()
    press(game, pygame.K_o, pygame.KMOD_CTRL, frames=2)
    click(game, game.modal.button_labelled("Discard changes"), frames=2)
    pick_in_dialog(game, mine)
    assert scene.model.name == "mine" and (scene.model.walls == walls).all()


def test_save_never_overwrites_a_shipped_maze(game):
    shipped = PAPER / "env-01.yaml"
    before = shipped.read_bytes()
    scene = editor(game, Maze.load(shipped), shipped)
    free = free_cell(scene)
    drag(game, [centre(scene, free), centre(scene, free)])
    assert scene.status_problem is None and scene.has_unsaved_edits()
    press(game, pygame.K_s, pygame.KMOD_CTRL, frames=2)
    # the dialog proposes a file in the user's folder, not the shipped one
    assert game.dialog is not None
    assert PAPER.resolve() not in game.dialog.current_file_path.resolve().parents
    pick_in_dialog(game, shipped)  # picked anyway: refused, Save as… offered
    assert shipped.read_bytes() == before
    assert game.modal is not None and "read-only" in game.modal.message
    assert [b.text for b in game.modal.buttons] == ["Save as…", "Cancel"]
    click(game, game.modal.button_labelled("Save as…"), frames=2)
    copy = game.mazes_dir / "my-env-01.yaml"
    pick_in_dialog(game, copy)
    assert copy.is_file() and Maze.load(copy).walls[free] and shipped.read_bytes() == before
    assert scene.path == copy and not scene.has_unsaved_edits()


def test_quit_without_saving_does_not_offer_the_training_again(games, tmp_path):
    from app.scenes.menu import MenuScene

    game = games()
    open_scene(game, MenuScene(game))
    train = train_scene(game)
    while train.run.episode < 1:  # a run worth the quit question: one whole episode
        train.step_once()
    game.autosave_scenes()  # an autosave from earlier in the session
    assert (tmp_path / "autosave" / "train" / "run.yaml").is_file()
    post(pygame.QUIT)
    game.run_frames(2)
    click(game, game.modal.button_labelled("Quit without saving"), frames=2)
    assert not game.running
    game.shutdown()
    assert not (tmp_path / "autosave" / "train").exists()
    game = games()
    open_scene(game, MenuScene(game))
    assert game.modal is None


def test_a_declined_or_saved_maze_is_not_offered_at_every_start(games, tmp_path):
    from app.scenes.editor import EditorScene
    from app.scenes.menu import MenuScene

    game = games()
    open_scene(game, MenuScene(game))
    scene = open_scene(game, EditorScene(game))
    drag(game, [centre(scene, (4, 2)), centre(scene, (4, 8))])
    game.shutdown()
    game = games()
    open_scene(game, MenuScene(game))
    assert "Restore the maze" in game.modal.window_display_title
    click(game, game.modal.button_labelled("Cancel"), frames=2)
    game.shutdown()
    game = games()  # the same autosave again: not asked twice
    menu = open_scene(game, MenuScene(game))
    assert game.modal is None and game.scene is menu
    game.shutdown()
    # a new edit is a new autosave: offered; restored and saved to a file, it is not offered again
    game = games()
    open_scene(game, MenuScene(game))
    scene = open_scene(game, EditorScene(game))
    drag(game, [centre(scene, (6, 2)), centre(scene, (6, 8))])
    game.shutdown()
    game = games()
    open_scene(game, MenuScene(game))
    click(game, game.modal.button_labelled("Restore"), frames=3)
    scene = game.scene
    assert scene.name == "editor" and scene.model.walls[6, 2:9].all()
    press(game, pygame.K_s, pygame.KMOD_CTRL, frames=2)
    pick_in_dialog(game, game.mazes_dir / "kept.yaml")
    assert not (tmp_path / "autosave" / "maze.yaml").exists()
    game.shutdown()
    game = games()
    open_scene(game, MenuScene(game))
    assert game.modal is None


def test_training_waits_behind_the_quit_question(game):
    train = train_scene(game)
    train.set_speed(5)  # 60 steps a second: one step a frame
    train.playing = True
    game.run_frames(10)
    while train.run.episode < 1:  # a run worth the quit question: one whole episode
        train.step_once()
    post(pygame.QUIT)
    game.run_frames(1)
    assert game.modal is not None
    steps = train.run.env_steps
    question = game.modal.message
    game.run_frames(30)
    assert train.run.env_steps == steps and game.modal.message == question
    click(game, game.modal.button_labelled("Cancel"), frames=2)
    game.run_frames(10)
    assert train.playing and train.run.env_steps > steps


# ---------------------------------------------------------------------- 2. the motion menu, one letter per meaning
def choose_in_menu(game, menu, text: str) -> None:
    """What pygame-gui posts when a drop-down option is picked."""
    import pygame_gui

    post(pygame_gui.UI_DROP_DOWN_MENU_CHANGED, ui_element=menu, text=text)
    game.run_frames(2)


def test_the_motion_menu_never_makes_an_obstacle_invalid(game):
    from app.scenes.editor import MOTION_LABELS

    scene = editor(game)
    click(game, button_with_text(scene, "Obstacle"))
    click_at(game, centre(scene, (5, 5)))
    assert scene.model.obstacles[(5, 5)] == ("random_walk", ()) and scene.selected == (5, 5)
    choose_in_menu(game, scene.motion_menu, MOTION_LABELS["patrol"])
    assert scene.model.obstacles[(5, 5)] == ("random_walk", ())  # no patrol without waypoints
    assert scene.status_problem is None and scene.motion == "patrol" and "Waypoint" in game.message
    click(game, button_with_text(scene, "Waypoint"))
    click_at(game, centre(scene, (5, 9)))
    assert scene.model.obstacles[(5, 5)] == ("patrol", ((5, 9),)) and scene.status_problem is None
    choose_in_menu(game, scene.motion_menu, MOTION_LABELS["static"])  # a valid change applies
    assert scene.model.obstacles[(5, 5)][0] == "static" and scene.status_problem is None
    choose_in_menu(game, scene.motion_menu, MOTION_LABELS["patrol"])  # it has waypoints: fine
    assert scene.model.obstacles[(5, 5)][0] == "patrol" and scene.status_problem is None


def test_a_shows_the_path_in_the_editor_as_in_the_train_view(game):
    scene = editor(game)
    assert scene.show_path
    press(game, pygame.K_p)  # P is the patrol letter, nothing else
    assert scene.show_path
    press(game, pygame.K_a)
    assert not scene.show_path
    keys = [key for key, _ in scene.help_lines()]
    assert "A" in keys and "P" not in keys


# ---------------------------------------------------------------------- 3. numbers students can read
def drawn_texts(game, frames: int = 1) -> list[str]:
    game.text.record = []
    game.run_frames(frames)
    texts = [text for text, _ in game.text.record]
    game.text.record = None
    return texts


def test_readable_numbers():
    from app.ui.wording import cell_name, fmt_q, q_range_text

    assert fmt_q(float("-inf")) == "blocked" and fmt_q(float("nan")) == "blocked"
    assert fmt_q(-0.04) == "0.0" and fmt_q(-0.06) == "-0.1" and fmt_q(2.25) == "+2.2"
    assert q_range_text(-0.02, 0.03) == "-0.02 … +0.03"  # never "0 … 0"
    assert q_range_text(0.011, 0.013, trained=False) == "+0.011 … +0.013 (not trained yet)"
    assert q_range_text(-0.3, 0.2) == "-0.3 … +0.2" and q_range_text(-40.2, 12.0) == "-40 … +12"
    assert cell_name((6, 1)) == "row 7, column 2"


def test_one_outlying_cell_does_not_turn_the_q_map_one_colour():
    """A value thousands above the rest (the seeing agent in a cell it never reaches) takes the
    top colour; the other cells still run from the bottom colour up, in order."""
    import numpy as np

    from app.ui.maze_view import MazeRenderer, heat_colour, heat_range

    values = np.arange(100, dtype=float).reshape(10, 10)
    values[3, 5] = 11_667.0
    lo, hi = heat_range(values)
    assert 0 <= lo < 10 and 85 < hi < 100
    surface = MazeRenderer().heatmap_surface(10, values, None, np.ones((10, 10), bool))
    colour = lambda r, c: tuple(surface.get_at((c * 10 + 5, r * 10 + 5)))[:3]  # noqa: E731
    assert colour(0, 0) == heat_colour(0.0) and colour(3, 5) == heat_colour(1.0)
    assert colour(5, 0) == heat_colour((50 - lo) / (hi - lo)) != colour(0, 0)


def test_q_readout_says_blocked_and_never_minus_zero(game):
    train = train_scene(game)
    press(game, pygame.K_q, frames=2)
    train.compute_q()
    cell = (0, 0)  # on env-01: N, NE, NW, W and SW leave the grid
    post(pygame.MOUSEMOTION, pos=train.viewport.centre(cell), rel=(0, 0), buttons=(0, 0, 0))
    texts = drawn_texts(game, frames=2)
    rows = [t for t in texts if t.startswith("N ") or t.startswith("S ")]
    assert rows and any("N blocked" in t for t in rows), rows
    assert not any("-inf" in t or "-0.0" in t or "nan" in t for t in texts)
    assert "0 … 0" not in texts and any(t.startswith("row 1, column 1: greedy move") for t in texts)


def test_p_has_one_value_the_slider_and_settings_agree(game):
    import pygame_gui

    train = train_scene(game)
    post(pygame_gui.UI_HORIZONTAL_SLIDER_MOVED, ui_element=train.p_slider, value=0.6)
    game.run_frames(2)
    assert train.run.guidance_p == 0.6
    click(game, button_with_text(train, "Settings…"), frames=2)
    form = game.windows[-1]
    assert form.inputs["guidance_p"].get_text() == "0.6"


def test_plots_have_axes_and_outliers_do_not_flatten_the_reward_curve():
    import numpy as np

    from app.ui.plots import PlotPanel
    from app.ui.text import TextCache

    pygame.font.init()  # alone, no game has started pygame's fonts
    values = np.concatenate([np.linspace(-300, 100, 200), [-10_000_000.0, -9_000_000.0]])
    panel = PlotPanel("episode reward", (255, 255, 255), smooth=10, robust=True)
    lo, hi = panel.y_limits(values)
    assert lo > -1000 and hi >= 99  # the bulk sets the scale, not the two loops
    text = TextCache()
    text.record = []
    panel.draw(pygame.Surface((420, 120)), pygame.Rect(0, 0, 420, 120), values, text, 14, now=0.0)
    drawn = [t for t, _ in text.record]
    rects = [r for t, r in text.record if t in ("episode 1", "202", "2 off the scale, drawn at its edge")]
    assert len(rects) == 3 and not any(a.colliderect(b) for i, a in enumerate(rects) for b in rects[i + 1 :])
    assert "episode 1" in drawn and "202" in drawn  # the x axis: episodes 1 … n
    assert str(int(round(hi))) in drawn  # the y axis: its range
    assert "2 off the scale, drawn at its edge" in drawn


def panel_texts(game, panel) -> str:
    """Every line of a side panel, scrolled through with posted wheel events over it."""
    pygame.mouse.set_pos(panel.rect.center)
    seen = drawn_texts(game)
    for _ in range(60):
        if not panel.hidden_below:
            break
        post(pygame.MOUSEWHEEL, x=0, y=-1, flipped=False, precise_x=0.0, precise_y=-1.0)
        seen += drawn_texts(game)
    return " ".join(seen)


def test_the_panel_explains_rewards_and_names_the_revisit_term(game):
    train = train_scene(game)
    train.show_details = True
    for _ in range(3):
        press(game, pygame.K_n)
    texts = panel_texts(game, train.panel.text)
    assert "reward of the last step (one move)" in texts and "revisit (−20 ×" in texts
    assert "sum over its steps" in texts and "ε: chance of a random move" in texts


# ---------------------------------------------------------------------- 4. obstacles and paths in every view
MARKED = Maze.from_text(
    "format: ddqna-maze/1\n"
    "name: marked\n"
    "grid:\n"
    "  - 'S.......'\n"
    "  - '..O.....'\n"
    "  - '........'\n"
    "  - '....O...'\n"
    "  - '........'\n"
    "  - '.O.....G'\n"
    "dynamic_obstacles:\n"
    "  - {cell: [1, 2], motion: random_walk}\n"
    "  - {cell: [3, 4], motion: patrol, waypoints: [[3, 7]]}\n"
    "  - {cell: [5, 1], motion: static}\n"
)


def test_obstacles_keep_their_letters_in_the_train_and_replay_views(game):
    from app.scenes.replay import ReplayScene
    from app.scenes.train import TrainScene

    letters: list[str] = []
    draw_letter = game.renderer.draw_letter

    def recording(surface, vp, cell, letter, colour):
        letters.append(letter)
        draw_letter(surface, vp, cell, letter, colour)

    game.renderer.draw_letter = recording
    config = AgentConfig.for_algo("ddqna", episodes=2, **SMALL)
    train = open_scene(game, TrainScene(game, MARKED, config=config))
    letters.clear()
    game.run_frames(1)
    assert sorted(letters) == ["F", "P", "R"]
    while not train.controller.finished:
        train.step_once()
    out = train.save_run()
    open_scene(game, ReplayScene(game, out))
    letters.clear()
    game.run_frames(1)
    assert sorted(letters) == ["F", "P", "R"]


def test_the_path_leaves_s_and_g_readable_and_is_not_the_goals_colour(game):
    from app.ui.maze_view import GOAL, SHORTEST

    assert SHORTEST != GOAL
    scene = editor(game, MARKED)
    assert scene.show_path and scene.status_path
    game.run_frames(1)
    vp = scene.viewport
    for kind, cell in (("start", MARKED.start), ("goal", MARKED.goal)):
        tile = game.renderer.tile(kind, vp.cell)
        shown = game.screen.subsurface(vp.cell_rect(cell)).copy()
        assert pygame.image.tobytes(shown, "RGB") == pygame.image.tobytes(tile, "RGB"), kind


# ---------------------------------------------------------------------- 5. names, not ids
def test_names_instead_of_ids_and_no_a_star_for_ddqn_star(game):
    from agents.learning.presets import preset_config
    from app.scenes.train import TrainScene

    train = open_scene(
        game, TrainScene(game, Maze.load(PAPER / "env-01.yaml"), config=preset_config("paper"))
    )
    texts = drawn_texts(game)
    assert "DDQNA as in the paper" in texts and "on env-01" in texts
    assert "training (with A* and ε)" in texts
    train.choose_algo("ddqn-star")
    game.run_frames(2)
    texts = drawn_texts(game)
    assert not any("(with A* and ε)" in t for t in texts) and "training (with ε)" in texts
    assert any(t.startswith("DDQN* ") for t in texts) and "ddqn-star" not in " ".join(texts)


def test_editor_cells_are_counted_from_one(game):
    scene = editor(game)
    post(pygame.MOUSEMOTION, pos=centre(scene, (6, 1)), rel=(0, 0), buttons=(0, 0, 0))
    texts = drawn_texts(game, frames=2)
    assert "row 7, column 2" in texts and "cell [6, 1]" not in texts


def test_help_explains_every_key_in_a_sentence(game):
    from app.core.help import help_sections

    for open_it in (editor, train_scene):
        open_it(game)
        for _, entries in help_sections(game.scene):
            for key, sentence in entries:
                assert sentence[0].isupper() and sentence.endswith("."), (key, sentence)
