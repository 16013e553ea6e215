"""Maze families in the app: train on a new maze each episode, test a local agent on the editor's maze."""

from __future__ import annotations

import numpy as np
import pytest
from test_app_scenes import PAPER, button_with_text, click, game, open_scene, pick_in_dialog, press, pygame  # noqa: F401

from agents.learning.presets import preset_of  # noqa: E402
from sim.generate import generate_maze  # noqa: E402
from sim.maze import Maze  # noqa: E402


@pytest.fixture
def two_sizes(tmp_path):
    """A family folder with two mazes of different sizes, so a stale view would show."""
    folder = tmp_path / "family"
    folder.mkdir()
    Maze.load(PAPER / "env-01.yaml").save(folder / "a.yaml")
    generate_maze(8, 13, n_dynamic=1, seed=5, name="small").save(folder / "b.yaml")
    return folder


def record_draws(game):
    """Every ``walls`` array the renderer is asked to draw (the static layer of the maze on screen)."""
    drawn = []
    renderer = game.renderer
    original_draw, original_base = renderer.draw_maze, renderer.base

    def draw_maze(surface, vp, walls, start, goal):
        drawn.append(np.array(walls))
        return original_draw(surface, vp, walls, start, goal)

    def base(walls, start, goal, px):
        drawn.append(np.array(walls))
        return original_base(walls, start, goal, px)

    renderer.draw_maze = draw_maze
    renderer.base = base
    return drawn


def family_from_settings(game, train, spec: str, button: str = "Train on the family") -> None:
    """Open the train scene's settings, type ``spec`` as the maze family and press ``button``."""
    click(game, button_with_text(train, "Settings…"), frames=2)
    click(game, game.windows[-1].button("Tests and mazes…"), frames=3)
    form = game.windows[-1]
    form.inputs["family"].set_text(spec)
    click(game, form.button(button), frames=3)
    accept_the_recipe(game)


def accept_the_recipe(game) -> None:
    """Answer the family's question (how long it takes here) with the whole recipe."""
    from app.scenes.train.family import FAMILY_SETTINGS

    if game.modal is not None and game.modal.window_display_title == "Train on the family":
        click(game, game.modal.button_labelled(f"Train {FAMILY_SETTINGS['episodes']:,} episodes"), frames=3)


def test_train_on_a_family_follows_the_maze_of_each_episode(game, two_sizes, tmp_path):
    from app.scenes.train import TrainScene

    train = open_scene(game, TrainScene(game, Maze.load(PAPER / "env-09-k1.yaml")))
    assert preset_of(train.config) == "classroom" and train.run.family is None
    family_from_settings(game, train, str(two_sizes))
    state = train.run
    assert (
        train.config.obs == "local"
        and len(state.family) == 2
        and train.family_spec == str(two_sizes.resolve())
    )
    assert state.env_steps == 0 and train.maze is state.env.maze and train.maze.name == "env-01"
    drawn = record_draws(game)
    seen = set()
    while state.episode < 8:
        train.step_once()
        drawn.clear()
        game.run_frames(1)
        maze = state.env.maze
        assert train.maze is maze and maze is state.family[state.maze_index]
        assert drawn and np.array_equal(drawn[-1], maze.walls)  # the view shows the env's maze
        assert (train.viewport.rows, train.viewport.cols) == maze.shape
        seen.add(maze.name)
    assert seen == {"env-01", "small"}
    # the Q map (local observations) is recomputed for, and drawn on, the maze of the moment
    press(game, pygame.K_q)
    shapes = set()
    while len(shapes) < 2 and state.episode < 16:  # until it has drawn on both mazes
        train.step_once()
        train._q_at = -1e9  # recompute now, not after Q_REFRESH_S
        game.run_frames(1)
        values, _ = train.q_grid
        assert values.shape == state.env.maze.shape and train.panel._heat_key[2] == id(state.env.maze)
        shapes.add(values.shape)
    assert len(shapes) == 2
    assert {h["maze"] for h in state.history} == {"env-01", "small"}
    # save: a family run (run.yaml names the spec), then back to the one maze
    out = train.save_run()
    from agents.runs.folder import load_run, read_run_family

    assert read_run_family(out) == str(two_sizes.resolve()) and load_run(out).config.obs == "local"
    # its autosave restores: the checkpoint's fingerprint is the family run's (first maze and spec)
    from app.autosave import Autosaver

    saver = Autosaver(tmp_path / "autosave")
    assert train.autosave(saver) is not None
    restored = saver.load_training()
    assert restored.family_spec == str(two_sizes.resolve())
    assert restored.trainer.runs[0].env_steps == state.env_steps
    click(game, button_with_text(train, "Settings…"), frames=2)
    click(game, game.windows[-1].button("Tests and mazes…"), frames=3)
    click(game, game.windows[-1].button("Train on one maze"), frames=3)
    assert train.run.family is None and preset_of(train.config) == "classroom"
    assert train.maze.name == "env-09-k1"


def test_family_spec_by_enter_and_bad_specs(game):
    from app.scenes.train import MAX_APP_FAMILY, TrainScene
    from app.ui.dialogs import ChoiceDialog

    train = open_scene(game, TrainScene(game, Maze.load(PAPER / "env-01.yaml")))
    for spec, expected in (
        ("nowhere/at/all", "neither a folder"),
        ("random:10by10", "ROWSxCOLS"),
        (f"random:10x10:count={MAX_APP_FAMILY + 1}", "at most"),
    ):
        family_from_settings(game, train, spec)
        assert isinstance(game.modal, ChoiceDialog) and expected in game.modal.text_block.html_text
        assert train.run.family is None and game.scene is train
        press(game, pygame.K_ESCAPE, frames=2)
        assert game.modal is None
    # a trained run is not thrown away without a question: Cancel keeps it, Discard switches
    press(game, pygame.K_n)
    family_from_settings(game, train, "random:8x8:count=5:seed=3")
    assert game.modal is not None and train.run.family is None
    click(game, game.modal.button_labelled("Cancel"), frames=2)
    assert train.run.family is None and train.run.env_steps == 1
    family_from_settings(game, train, "random:8x8:count=5:seed=3")
    click(game, game.modal.button_labelled("Discard run"), frames=3)
    assert len(train.run.family) == 5 and train.family_spec == "random:8x8:count=5:seed=3"
    assert train.maze.shape == (8, 8)


def test_family_training_autosaves_and_restores(tmp_path):
    from test_app_autosave import FakeClock, new_game

    from app.scenes.menu import MenuScene
    from app.scenes.train import TrainScene

    clock = FakeClock()
    game = new_game(tmp_path, clock)
    train = open_scene(game, TrainScene(game, Maze.load(PAPER / "env-01.yaml")))
    assert train.use_family("random:8x8:count=4:seed=11")
    accept_the_recipe(game)
    while train.run.episode < 5:
        train.step_once()
    for _ in range(3):
        train.step_once()
    index = train.run.maze_index
    game.shutdown()
    expected = [(r.action, r.cell_after, r.source) for _ in range(40) for r in train.trainer.step()]
    game = new_game(tmp_path, clock)
    try:
        open_scene(game, MenuScene(game))
        assert "maze family random:8x8:count=4:seed=11" in game.modal.confirmation_text.html_text
        click(game, game.modal.confirm_button, frames=4)
        restored = game.scene
        assert restored.family_spec == "random:8x8:count=4:seed=11" and restored.run.maze_index == index
        assert restored.maze is restored.run.family[index]
        assert [
            (r.action, r.cell_after, r.source) for _ in range(40) for r in restored.trainer.step()
        ] == expected
    finally:
        game.shutdown()


@pytest.fixture
def local_run(tmp_path):
    """An (untrained) local-observation run of a maze family."""
    import torch

    from agents.learning.config import AgentConfig
    from agents.learning.trainer import Trainer
    from agents.runs.folder import write_run
    from sim.families import parse_family

    torch.set_num_threads(1)
    spec = "random:10x10:count=3:seed=0"
    family = parse_family(spec)
    config = AgentConfig.for_algo("ddqna", obs="local", episodes=5)
    trainer = Trainer([family[0]], [config], [0], families=[family])
    out = tmp_path / "runs" / "local"
    write_run(
        out,
        maze=family[0],
        config=config,
        seed=0,
        weights=trainer.weights(0),
        history=[],
        train_stats={"env_steps": 0, "updates": 0, "wall_seconds": 0.0, "steps_per_second": 0.0},
        plot=False,
        family=spec,
    )
    return out


def test_replay_tests_a_local_agent_on_the_editor_maze(game, local_run):
    from agents.runs.evaluate import evaluate
    from agents.runs.folder import load_run
    from app.scenes.editor import EditorScene
    from app.scenes.replay import ReplayScene

    unseen = generate_maze(9, 11, n_dynamic=1, seed=77, name="unseen")
    editor = open_scene(game, EditorScene(game, unseen))
    click(game, button_with_text(editor, "Test run…"))
    pick_in_dialog(game, local_run)
    game.run_frames(2)
    replay = game.scene
    assert isinstance(replay, ReplayScene) and replay.maze == unseen and not replay.on_own_maze
    replay.entries["episodes"].set_text("4")
    replay.entries["seed"].set_text("3")
    click(game, button_with_text(replay, "Run tests"))
    replay.wait_for_tests()
    game.run_frames(2)
    assert len(replay.episodes) == 4 and replay.summary["maze"] == "unseen"
    assert all(tuple(e["path"][0]) == unseen.start for e in replay.episodes)
    run = load_run(local_run)
    direct = evaluate(
        run.policy(unseen),
        unseen,
        episodes=4,
        seed=3,
        algo="ddqna",
        reward=run.config.reward,
        obs="local",
        max_steps=run.config.max_steps,
        blocked_move=run.config.blocked_move,
    )
    assert [e["path"] for e in direct.episodes] == [e["path"] for e in replay.episodes]
    # M: back to the run's own maze (the family's first), and to the editor's again
    press(game, pygame.K_m, frames=2)
    assert replay.on_own_maze and replay.maze.name == run.maze.name and replay.episodes == []
    press(game, pygame.K_m, frames=2)
    assert replay.maze == unseen
    press(game, pygame.K_ESCAPE, frames=2)
    assert game.scene is editor
