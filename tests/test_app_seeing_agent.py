"""The editor's "Seeing agent": the pre-trained local-observation agent runs on the editor's maze
in the train view, with the Q map and the reward terms, and learns nothing. Driven by posted
events under SDL's dummy driver; the shipped folder is replaced by a small run made here (the
real one may not exist yet), by pointing ``agents.runs.shipped.SEEING_AGENT`` at it."""

from __future__ import annotations

import pytest
import torch
from test_app_class_success import drawn_texts, panel_texts
from test_app_scenes import (  # noqa: F401  (the game fixture)
    PAPER,
    button_with_text,
    click,
    game,
    open_scene,
    press,
    pygame,
)

from agents.learning.config import AgentConfig
from agents.runs import shipped
from agents.runs.folder import load_run
from agents.runs.shipped import preset_start
from app.ui.wording import SEEING_EXPLAINED
from sim.generate import generate_maze
from sim.maze import Maze

from conftest import ROOT

FAMILY = "random:8x8:count=4:seed=0"
#: The shipped agent's settings (``obs: local``, ``local_view: 9``, the move mask with the
#: obstacles' reach, the progress reward), with a tiny network and a few short episodes so the
#: run is made in seconds.
CONFIG = {
    "episodes": 3,
    "max_steps": 40,
    "obs": "local",
    "local_view": 9,
    "action_mask": True,
    "mask_obstacles": True,
    "progress_reward": True,
    "hidden": 8,
    "batch_size": 8,
    "learning_starts": 16,
}


@pytest.fixture(scope="module")
def seeing_run(tmp_path_factory):
    """A local-observation DDQNA run trained a few episodes on a maze family, saved like any run."""
    from app.scenes.train.controller import TrainController
    from sim.families import parse_family

    family = parse_family(FAMILY)
    config = AgentConfig.for_algo("ddqna", **CONFIG)
    c = TrainController(family[0], config=config, family=family, family_spec=FAMILY, eval_every=0)
    while c.step_once():
        pass
    return c.save_run(tmp_path_factory.mktemp("runs"))


@pytest.fixture
def shipped_here(seeing_run, monkeypatch):
    """The editor's seeing agent is ``seeing_run``."""
    monkeypatch.setattr(shipped, "SEEING_AGENT", seeing_run)
    return seeing_run


def finish_episode(game, train, most_frames: int = 600) -> None:
    """E, then frames until the episode has ended (each frame steps within a time budget, so
    how many frames an episode takes depends on the machine)."""
    press(game, pygame.K_e, frames=1)
    for _ in range(most_frames):
        if not train.controller.to_episode_end:
            return
        game.run_frames(1)
    raise AssertionError(f"the episode did not end within {most_frames} frames")


def editor_on(game, maze):
    from app.scenes.editor import EditorScene

    return open_scene(game, EditorScene(game, maze))


def watch_from_editor(game, maze):
    """The editor on ``maze``, its "Seeing agent" button clicked: (editor, train scene)."""
    from app.scenes.train import TrainScene

    editor = editor_on(game, maze)
    click(game, button_with_text(editor, "Seeing agent"))
    game.run_frames(2)
    assert isinstance(game.scene, TrainScene), game.message
    return editor, game.scene


def same_weights(a, b) -> bool:
    return set(a) == set(b) and all(torch.equal(a[k], b[k]) for k in a)


def test_the_button_watches_the_seeing_agent_on_the_editors_maze_of_any_size(game, shipped_here):
    maze = generate_maze(14, 9, n_dynamic=1, seed=3)  # not the family's 8x8
    editor, train = watch_from_editor(game, maze)
    c = train.controller
    assert c.watching and c.base_maze == editor.model.to_maze() and c.maze.shape == (14, 9)
    assert (c.config.epsilon_start, c.config.epsilon_end, c.config.guidance_p) == (0.0, 0.0, 0.0)
    assert c.evaluator is None and c.config.learning_starts == 10**9
    assert same_weights(c.trainer.weights(0), load_run(shipped_here).weights)
    press(game, pygame.K_ESCAPE, frames=2)
    assert game.scene is editor
    press(game, pygame.K_w, frames=3)  # the key does what the button does
    assert game.scene.name == "train" and game.scene.controller.watching


def test_stepping_many_times_changes_no_weight(shipped_here):
    from app.scenes.train.controller import TrainController

    c = TrainController.watch(Maze.load(PAPER / "env-03.yaml"), shipped_here, episodes=4)
    saved = load_run(shipped_here).weights
    steps = 0
    while c.step_once():
        steps += 1
        assert c.last.source == "network" and c.last.epsilon == 0.0
    assert steps >= 4 and c.episodes_done == 4
    assert c.run.updates == 0 and c.sources_total["random"] == c.sources_total["astar"] == 0
    assert same_weights(c.trainer.weights(0), saved)
    assert not c.unsaved()


def test_the_panel_says_it_is_the_network_alone_and_hides_what_trains(game, shipped_here):
    _editor, train = watch_from_editor(game, Maze.load(PAPER / "env-01.yaml"))
    labels = {getattr(w, "text", None) for w in train._widgets}
    assert not labels & {
        "Save run",
        "Restart",
        "Settings…",
        "Replay",
        "Paper's DDQNA",
        "Classroom DDQNA",
        "Paper's",
        "Classroom",
    }
    assert train.algo_menu is None and not train.p_slider.is_enabled
    finish_episode(game, train)
    assert train.controller.episodes_done >= 1
    texts = drawn_texts(game, frames=2)
    shown = " ".join(texts)
    heading = texts.index("Pre-trained seeing agent")  # "(no training)" leads the line under it at 1x
    assert texts[heading + 1] == "no training: the network alone: ε 0, no A*; on env-01"
    assert "goal rate (the network alone)" in texts
    assert "training (with A* and ε)" not in shown and "test (the network alone)" not in shown
    assert "after the run" not in shown and "tests are off" not in shown


def test_the_q_map_and_the_reward_terms_work_as_in_training(game, shipped_here):
    _editor, train = watch_from_editor(game, Maze.load(PAPER / "env-01.yaml"))
    press(game, pygame.K_n, frames=2)
    press(game, pygame.K_q, frames=2)
    train.compute_q()
    assert train.q_grid is not None and train.q_grid[0].shape == (10, 10)
    cell = (0, 0)
    pygame.event.post(
        pygame.event.Event(pygame.MOUSEMOTION, pos=train.viewport.centre(cell), rel=(0, 0), buttons=(0, 0, 0))
    )
    texts = drawn_texts(game, frames=2)
    assert any(t.startswith("row 1, column 1: greedy move") for t in texts)
    assert "Q map: best value per cell" in texts and not any("not trained yet" in t for t in texts)
    everything = panel_texts(game, train.panel.text)  # the details are below: scroll to them
    assert "reward of the last step (one move)" in everything and "closer to goal" in everything
    assert SEEING_EXPLAINED.split(":")[0] in everything and "chance that a training move" not in everything


def test_back_asks_nothing_and_train_offers_no_continuation(game, shipped_here):
    from app.scenes.train import TrainScene

    maze = Maze.load(PAPER / "env-01.yaml")
    editor, train = watch_from_editor(game, maze)
    finish_episode(game, train)
    assert train.controller.run.env_steps > 0
    assert train.unsaved_work() is None and game.unsaved_scenes() == []
    press(game, pygame.K_r, frames=2)  # Restart would put an untrained network in its place
    press(game, pygame.K_s, mod=pygame.KMOD_CTRL, frames=2)
    assert same_weights(train.controller.trainer.weights(0), load_run(shipped_here).weights)
    assert not any(game.runs_dir.iterdir())  # nothing was saved
    press(game, pygame.K_ESCAPE, frames=2)
    assert game.scene is editor and game.modal is None and game.kept_training is None
    click(game, button_with_text(editor, "Train"), frames=3)
    assert game.modal is None and isinstance(game.scene, TrainScene)
    c = game.scene.controller  # a new classroom run: from the shipped agent's file, not the watched one
    assert not c.watching and c.run.episode == 0
    assert c.run.started_from == str(preset_start("classroom"))


def test_a_training_kept_before_stays_kept(game, shipped_here):
    maze = Maze.load(PAPER / "env-01.yaml")
    editor = editor_on(game, maze)
    click(game, button_with_text(editor, "Train"), frames=3)
    press(game, pygame.K_n, frames=2)
    training = game.scene.controller
    press(game, pygame.K_ESCAPE, frames=2)
    assert game.kept_training is training and training.unsaved()
    click(game, button_with_text(editor, "Seeing agent"), frames=3)
    assert game.scene.controller.watching
    press(game, pygame.K_ESCAPE, frames=2)
    assert game.scene is editor and game.kept_training is training


def test_a_watched_agent_is_no_training_to_autosave(tmp_path, shipped_here):
    from test_app_autosave import FakeClock, new_game

    g = new_game(tmp_path, FakeClock())
    try:
        editor = editor_on(g, Maze.load(PAPER / "env-01.yaml"))
        click(g, button_with_text(editor, "Seeing agent"), frames=3)
        assert g.scene.controller.watching
        press(g, pygame.K_e, frames=20)
        assert g.scene.controller.run.env_steps > 0
        g.autosave_scenes()
        assert g.autosave.training_folder() is None
    finally:
        g.shutdown()


def test_a_finished_watch_runs_on(game, shipped_here):
    from app.scenes.train import TrainScene
    from app.scenes.train.controller import TrainController

    c = TrainController.watch(Maze.load(PAPER / "env-01.yaml"), shipped_here, episodes=1)
    while c.step_once():
        pass
    train = open_scene(game, TrainScene(game, controller=c))
    assert train.play_button.text == "Run 100 more"
    assert "The seeing agent ran 1 episode. Run 100 more (Space)." in " ".join(drawn_texts(game))
    press(game, pygame.K_SPACE, frames=2)
    assert c.config.episodes == 101 and c.playing


def test_a_missing_or_unreadable_agent_is_a_message_and_the_editor_stays(game, tmp_path, monkeypatch):
    from app.ui.dialogs import ChoiceDialog

    monkeypatch.setattr(shipped, "SEEING_AGENT", tmp_path / "agents" / "seeing-10x10")
    editor = editor_on(game, Maze.load(PAPER / "env-01.yaml"))
    click(game, button_with_text(editor, "Seeing agent"), frames=3)
    assert game.scene is editor and isinstance(game.modal, ChoiceDialog)
    assert "not installed" in game.modal.text_block.html_text
    press(game, pygame.K_ESCAPE, frames=2)
    assert game.modal is None
    damaged = tmp_path / "agents" / "seeing-10x10"
    damaged.mkdir(parents=True)
    (damaged / "run.yaml").write_text("not: [a run")
    click(game, button_with_text(editor, "Seeing agent"), frames=3)
    assert game.scene is editor and isinstance(game.modal, ChoiceDialog)
    assert game.modal.window_display_title == "Cannot run the seeing agent"


def test_an_invalid_maze_is_refused_with_its_reason(game, shipped_here):
    editor = editor_on(game, Maze.load(ROOT / "saves" / "mazes" / "classroom" / "painted-corridor.yaml"))
    (r, c), model = editor.model.goal, editor.model
    for cell in [(r + dr, c + dc) for dr in (-1, 0, 1) for dc in (-1, 0, 1)]:
        model.paint_wall(cell)  # the goal walled in: no path to it
    editor._revalidate()
    assert editor.status_problem
    click(game, button_with_text(editor, "Seeing agent"), frames=3)
    assert game.scene is editor and game.modal is None
    assert game.message.startswith("cannot run the seeing agent on an invalid maze")


@pytest.mark.parametrize(
    "scale, rate", [(1.5, "goal rate (the network alone)"), (2.0, "network's goal rate")]
)
def test_the_projector_names_it_too(tmp_path, shipped_here, scale, rate):
    from app.core.game import Game
    from app.scenes.train import TrainScene
    from app.scenes.train.controller import TrainController

    c = TrainController.watch(Maze.load(PAPER / "env-01.yaml"), shipped_here)
    game = Game(size=(1280, 800), ui_scale=scale, autosave_dir=None)
    try:
        train = open_scene(game, TrainScene(game, controller=c))
        assert train.projector
        finish_episode(game, train)
        texts = drawn_texts(game, frames=2)
        # the narrow column: short forms, the rate on one line beside its value, nothing scrolled away
        assert texts[:2] == ["Seeing agent", "speed 10/s"] and rate in texts
        assert " ".join(texts[2:4]).startswith("pre-trained, no training: ε 0, no A*; on env-01")
        assert "test goal rate" not in texts and "training goal rate" not in texts
        # the last episode line (short form "last: " when its ending is long)
        assert (
            any(t.startswith(("last episode: ", "last: ")) for t in texts)
            and not train.panel.text.hidden_below
        )
    finally:
        game.text.record = None
        game.shutdown()


def test_the_watching_view_fits_at_every_scale(tmp_path, shipped_here):
    """The layout rules of ``test_app_layout`` (nothing overlaps, leaves the window or is clipped;
    the F1 help's pages) for the watching train view, its Q map and details open, at each scale
    from its minimum window to 1280x800."""
    from test_app_layout import check_help, check_scene, frame, sizes

    from app.core.game import Game
    from app.scenes.train import TrainScene
    from app.scenes.train.controller import TrainController

    c = TrainController.watch(generate_maze(12, 12, n_dynamic=1, seed=277704), shipped_here, episodes=2)
    while c.step_once():
        pass
    game = Game(size=(1280, 800), autosave_dir=None)
    problems: list[str] = []
    try:
        train = open_scene(game, TrainScene(game, controller=c))
        train.show_q, train.show_details, train.hover = True, True, (1, 1)
        c.q_table()
        for scale in (1.0, 1.5, 2.0):
            if scale != game.ui_scale:
                game.set_ui_scale(scale)
            for size in (sizes(scale)[0], (1280, 800)):
                game.resized(size)
                frame(game)
                problems += check_scene(game, f"watching at {scale:g}x {size[0]}x{size[1]}")
            game.help_visible = True
            game.run_frames(1)
            problems += check_help(game, f"watching at {scale:g}x")
            game.help_visible = False
        assert not problems, "\n".join(problems[:40])
    finally:
        game.text.record = None
        game.shutdown()
