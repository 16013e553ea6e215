"""The app's default (the classroom preset, named as beyond the paper), the paper's DDQNA one menu
choice away, a failing greedy test explained with a one-click fix, and the editor's A* search
animation, by posted events under SDL's dummy driver."""

from __future__ import annotations

import numpy as np
import pygame
import pygame_gui
from test_app_class_success import MARKED, drawn_texts
from test_app_scenes import (  # noqa: F401  (the game fixture)
    PAPER,
    ROOT,
    button_with_text,
    centre,
    click,
    drag,
    game,
    open_scene,
    post,
    press,
)

from agents.learning.diagnosis import greedy_walk
from agents.learning.presets import preset_config, preset_of
from agents.runs.shipped import SEEING_AGENT
from app.ui.wording import CLASSROOM_BEYOND, SEEING_START
from sim.astar import shortest_path
from sim.constants import Action
from sim.maze import Maze
from sim.moves import classify_move

SMALL = {"hidden": 16, "batch_size": 8, "learning_starts": 16}


def choose(game, menu, text: str) -> None:
    """What pygame-gui posts when a drop-down option is picked."""
    post(pygame_gui.UI_DROP_DOWN_MENU_CHANGED, ui_element=menu, text=text)
    game.run_frames(2)


def test_the_editor_trains_the_classroom_preset_and_the_paper_is_one_choice_away(game):
    from app.scenes.editor import EditorScene

    open_scene(game, EditorScene(game, Maze.load(PAPER / "env-01.yaml")))
    press(game, pygame.K_t, frames=3)
    train = game.scene
    assert train.name == "train" and preset_of(train.config) == "classroom"
    c = train.controller  # the agent that sees, from the shipped seeing agent, learning this maze
    assert c.run.started_from == str(SEEING_AGENT) and c.config.obs == "local"
    texts = drawn_texts(game)
    assert "DDQNA classroom" in texts  # named on screen as beyond the paper, and where it starts:
    joined = " ".join(texts)  # wrapped
    assert f"{CLASSROOM_BEYOND}; on env-01" in joined and SEEING_START in joined
    c.finish_evaluation()  # the greedy test curve's first point: the agent as it starts
    assert [r["episode"] for r in c.eval_rows] == [0]
    assert "10 greedy episodes before it trained here, every 50" in drawn_texts(game)
    assert train.algo_menu.selected_option[0] == "DDQNA classroom"
    choose(game, train.algo_menu, "DDQNA paper")
    train = game.scene
    assert train.config == preset_config("paper") and game.modal is None  # nothing to lose yet
    texts = drawn_texts(game)
    assert "DDQNA as in the paper" in texts and "on env-01" in texts
    assert not any(t.startswith("beyond the paper") for t in texts)
    assert train.algo_menu.selected_option[0] == "DDQNA paper"


def test_the_paper_preset_is_one_click_on_the_toolbar_and_back(game):
    from app.scenes.editor import EditorScene

    open_scene(game, EditorScene(game, Maze.load(PAPER / "env-01.yaml")))
    press(game, pygame.K_t, frames=3)
    train = game.scene
    assert preset_of(train.config) == "classroom" and train.preset_button.text == "Paper's DDQNA"
    click(game, train.preset_button)
    train = game.scene
    assert train.config == preset_config("paper") and game.modal is None  # nothing trained yet
    assert train.algo_menu.selected_option[0] == "DDQNA paper"
    assert "DDQNA as in the paper" in drawn_texts(game)
    assert train.preset_button.text == "Classroom DDQNA"
    click(game, train.preset_button)
    assert preset_of(game.scene.config) == "classroom" and game.scene.preset_button.text == "Paper's DDQNA"


def test_on_a_projector_the_switch_takes_restarts_place_and_the_numbers_stay_on_screen():
    from app.commands.gui import window_size_for
    from app.core.game import Game
    from app.scenes.train import TrainScene

    game = Game(size=window_size_for((1280, 800)), ui_scale=2.0, autosave_dir=None)
    try:
        train = open_scene(game, TrainScene(game, Maze.load(PAPER / "env-01.yaml")))
        labels = {getattr(w, "text", None) for w in train._widgets}
        assert train.projector and train.preset_button.text == "Paper's" and "Restart" not in labels
        click(game, train.preset_button)
        assert preset_of(game.scene.config) == "paper" and game.scene.preset_button.text == "Classroom"
        press(game, pygame.K_r, frames=2)  # Restart stays on its key
        assert game.scene.controller.run.episode == 0 and game.modal is None  # nothing to lose: no question
    finally:
        game.text.record = None
        game.shutdown()


def failing_scene(game):
    """A paper-DDQNA train view whose network prefers east everywhere, after 150 episodes at a 95 %
    training goal rate and a greedy test at 0 %."""
    from app.scenes.train import TrainScene

    train = open_scene(game, TrainScene(game, MARKED, config=preset_config("paper", **SMALL)))
    c = train.controller
    c.trainer.q_values = lambda _run, obs: np.tile(np.eye(8)[int(Action.E)], (len(obs), 1))
    c.goal_rate[:] = [95.0] * 150
    c.evaluator.rows.append(
        {"episode": 150, "test_episodes": 10, "goal_rate": 0.0, "reward_mean": -9000.0, "steps_mean": 1000.0}
    )
    return train


def test_a_failing_greedy_test_is_explained_and_fixed_in_one_click(game):
    from app.ui.wording import explain_walk

    train = failing_scene(game)
    greedy = np.full(MARKED.shape, int(Action.E))
    walk = greedy_walk(MARKED.walls, MARKED.start, MARKED.goal, greedy)
    assert walk.kind == "blocked"  # east along the top row into the grid's edge
    words = explain_walk(walk, classify_move(MARKED.walls, walk.cell, walk.action))
    assert "repeats a blocked move at row 1, column 8" in words and "off the grid" in words
    texts = drawn_texts(game)
    assert any(words.startswith(t) for t in texts if t.startswith("The network alone"))
    button = train.fix_button
    assert button.visible and button.text == "Train with the classroom setting"
    click(game, button, frames=3)
    train = game.scene
    # the classroom's settings where SMALL's differ (its network among them): the network that
    # sees, from the shipped seeing agent
    assert train.config == preset_config("classroom", batch_size=8, learning_starts=16)
    assert train.controller.run.started_from == str(SEEING_AGENT)
    train.controller.finish_evaluation()  # its test at episode 0 passes: nothing to explain
    assert train.controller.diagnosis() is None and not train.fix_button.visible


CORRIDOR = ROOT / "saves" / "mazes" / "classroom-crossing" / "corridor.yaml"


def east_weights(weights):
    """``weights`` made to prefer east in every cell: a network that walks one fixed path."""
    out = {k: v.clone() for k, v in weights.items()}
    last = max(k for k in out if k.endswith(".weight"))
    out[last].zero_()
    out[last.replace("weight", "bias")].zero_()
    out[last.replace("weight", "bias")][0, int(Action.E)] = 10.0
    return out


def test_test_episodes_that_hit_the_patrol_are_explained_and_the_agent_that_sees_is_one_click(game):
    from app.scenes.train import TrainScene
    from app.ui.wording import SEEING_FIX

    maze = Maze.load(CORRIDOR)  # a patrol walks to and fro across the corridor's shortest path
    train = open_scene(game, TrainScene(game, maze, config=preset_config("paper", **SMALL)))
    c = train.controller
    east = east_weights(c.trainer.weights(0))
    c.trainer.weights = lambda _run: east
    c.trainer.q_values = lambda _run, obs: np.tile(np.eye(8)[int(Action.E)], (len(obs), 1))
    c.goal_rate[:] = [23.0] * 650  # a 23-point gap: failing, under the old 30-point rule unexplained
    c.evaluator.start(c.trainer.weights(0), 650)
    c.finish_evaluation()  # the real greedy test episodes: east into the patrol
    hits = c.diagnosis().collisions
    assert hits is not None and (hits.hits, hits.at_cell, hits.motion) == (10, 10, "patrol")
    words = (
        f"All 10 test episodes hit the patrol at row 4, column {hits.cell[1] + 1} at step {hits.steps[0]}: "
        "this network sees only its own cell, so it cannot wait or go round."
    )
    assert " ".join(drawn_texts(game)).find(words[:60]) >= 0  # on screen (wrapped)
    button = train.fix_button
    assert button.visible and button.text == SEEING_FIX
    click(game, button, frames=3)
    train = game.scene
    assert preset_of(train.config) == "classroom" and train.controller.run.started_from == str(SEEING_AGENT)


def test_an_agent_that_sees_and_still_hits_says_so_and_offers_to_train_on():
    from agents.learning.diagnosis import Collisions
    from app.ui.wording import explain_collisions

    hits = Collisions(10, 7, "random_walk", (3, 4), 5, (4, 6, 12))
    words = explain_collisions(hits, sees=True, others=2)
    assert words == (
        "7 of 10 test episodes hit an obstacle, 5 a random walker at row 4, column 5 at steps 4 to 12: "
        "it sees the obstacles but has not learnt to wait or go round this one yet."
    )
    short = explain_collisions(Collisions(10, 10, "patrol", (6, 5), 10, (14,)), sees=False, short=True)
    assert short == "Network alone: all 10 tests hit the patrol at row 7, column 6 at step 14."


def test_no_explanation_while_the_test_keeps_up(game):
    train = failing_scene(game)
    train.controller.evaluator.rows[-1]["goal_rate"] = 0.9
    texts = drawn_texts(game, frames=2)
    assert "test (the network alone)" in texts  # the panel is drawn...
    assert not any(t.startswith("The network alone") for t in texts)  # ...with nothing to explain
    assert not train.fix_button.visible


def test_the_editor_animates_the_a_star_search(game):
    from app.scenes.editor import EditorScene

    maze = Maze.load(PAPER / "env-01.yaml")
    scene = open_scene(game, EditorScene(game, maze))
    click(game, button_with_text(scene, "A* search"))
    search = scene.search
    assert search is not None and search.k == 0 and search.frontier == {maze.start}
    game.run_frames(10, dt=0.1)  # one second
    assert 0 < search.k < search.steps
    assert search.closed == set(search.trace.expanded[: search.k])
    assert search.frontier and not (search.frontier & search.closed)
    texts = drawn_texts(game)
    assert any(t.startswith(f"A* search, step {search.k} of {search.steps}") for t in texts)
    game.run_frames(int(10 * search.steps / search.rate), dt=0.1)  # the rest, within the hold
    assert search.done and search.trace.path == shortest_path(maze.walls, maze.start, maze.goal)
    assert any(t.startswith("A* search done") for t in drawn_texts(game))
    # an edit starts the search again on the new maze
    free = next(
        (r, c)
        for r in range(maze.rows)
        for c in range(maze.cols)
        if not maze.walls[r, c]
        and (r, c) not in (maze.start, maze.goal)
        and (r, c) not in scene.model.obstacles
    )
    drag(game, [centre(scene, free), centre(scene, free)])
    assert scene.search is not search and scene.search.matches(scene.model.walls, maze.start, maze.goal)
    press(game, pygame.K_s)
    assert scene.search is None


def test_the_train_view_says_it_is_loading_before_it_appears(game):
    from app.core.stack import BUSY_TEXT
    from app.scenes.editor import EditorScene

    open_scene(game, EditorScene(game, Maze.load(PAPER / "env-01.yaml")))
    post(pygame.KEYDOWN, key=pygame.K_t, mod=0, unicode="t", scancode=0)
    texts = drawn_texts(game)  # the frame in which the train view is built
    assert game.scene.name == "train" and BUSY_TEXT["train"] in texts


def test_the_family_says_how_long_it_takes_here_and_offers_a_tenth(game):
    from app.scenes.train import TrainScene
    from app.scenes.train.family import FAMILY_SETTINGS

    train = open_scene(game, TrainScene(game, Maze.load(PAPER / "env-01.yaml")))
    for _ in range(30):
        train.step_once()
    click(game, button_with_text(train, "Settings…"), frames=2)
    click(game, game.windows[-1].button("Tests and mazes…"), frames=3)
    form = game.windows[-1]
    form.inputs["family"].set_text("random:8x8:count=4:seed=2")
    click(game, form.button("Train on the family"), frames=3)
    question = game.modal
    episodes = FAMILY_SETTINGS["episodes"]
    assert question.window_display_title == "Train on the family"
    assert f"{episodes:,} episodes" in question.message and "on this computer" in question.message
    assert "about" in question.message or "under a minute" in question.message
    labels = [b.text for b in question.buttons]
    assert labels[0] == f"Train {episodes:,} episodes" and labels[1].startswith(f"Train {episodes // 10:,} (")
    click(game, question.button_labelled(labels[1]), frames=3)
    click(game, game.modal.button_labelled("Discard run"), frames=3)  # the 30 steps: asked first
    assert train.family and train.config.episodes == episodes // 10 and train.config.obs == "local"


def test_the_demo_writes_eval_csv(tmp_path, monkeypatch):
    from types import SimpleNamespace

    from agents.learning.periodic_eval import read_eval_csv
    from app.commands import demo

    monkeypatch.setattr(demo, "RUNS_ROOT", tmp_path)
    monkeypatch.setattr(demo, "DEMO_EPISODES", 6)
    monkeypatch.setattr(demo, "DEMO_EVAL_EVERY", 3)
    monkeypatch.setattr(demo, "DEMO_TEST_EPISODES", 2)
    assert demo.run(SimpleNamespace()) == 0
    (out,) = tmp_path.iterdir()
    assert [row["episode"] for row in read_eval_csv(out)] == [3, 6]


def test_the_help_turns_its_pages_when_one_is_not_enough(game):
    from app.core.help import help_pages, help_sections
    from app.scenes.train import TrainScene

    game.set_ui_scale(2.0)
    open_scene(game, TrainScene(game, MARKED, config=preset_config("classroom", **SMALL)))
    press(game, pygame.K_F1)
    pages = help_pages(game.canvas, help_sections(game.scene))
    assert game.help_visible and len(pages) >= 2 and game.help_drawn.page == 0
    assert game.help_drawn.pieces == pages[0].pieces
    texts = drawn_texts(game)
    assert f"page 1 of {len(pages)}: Right / Left turn the pages, any other key closes" in texts
    press(game, pygame.K_RIGHT)
    assert game.help_visible and game.help_drawn.pieces == pages[1].pieces
    press(game, pygame.K_LEFT)
    assert game.help_drawn.pieces == pages[0].pieces
    press(game, pygame.K_x)
    assert not game.help_visible


def test_before_the_first_episode_ends_the_panel_says_it_runs(game):
    from app.scenes.train import TrainScene

    open_scene(game, TrainScene(game, MARKED, config=preset_config("classroom", **SMALL)))
    assert "press Space to train, N for one step" in drawn_texts(game)
    press(game, pygame.K_n)
    press(game, pygame.K_n)
    texts = drawn_texts(game)
    assert "first episode: step 2" in texts and "press Space to train, N for one step" not in texts
