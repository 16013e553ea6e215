"""The named presets (``classroom``, ``paper``) and the greedy-walk diagnosis, without a window."""

from __future__ import annotations

import numpy as np
import pytest

from agents.errors import AgentError
from agents.learning.config import AgentConfig, parse_overrides
from agents.learning.diagnosis import GAP_POINTS, greedy_walk, needs_explaining
from agents.learning.presets import PRESETS, app_default, beyond_paper, preset_config, preset_of
from sim.constants import Action


def test_the_paper_preset_is_the_papers_ddqna_and_classroom_goes_beyond_it():
    assert preset_config("paper") == AgentConfig.for_algo("ddqna")
    classroom = preset_config("classroom")
    assert beyond_paper(classroom) == {k: v for k, v in PRESETS["classroom"].items() if k != "algo"}
    assert beyond_paper(classroom)  # the classroom default is not the paper's
    assert preset_of(classroom) == "classroom" and preset_of(preset_config("paper", episodes=50)) == "paper"
    assert preset_of(classroom.replace(gamma=0.9)) is None
    assert app_default("ddqna") == classroom and app_default("ddqn") == AgentConfig.for_algo("ddqn")
    with pytest.raises(AgentError, match="unknown preset 'class'"):
        preset_config("class")


def grid(rows: list[str]) -> np.ndarray:
    return np.array([[ch == "#" for ch in row] for row in rows])


def test_the_greedy_walk_names_a_blocked_move_a_loop_or_the_goal():
    walls = grid(["....", ".#..", "....", "...."])
    greedy = np.full((4, 4), int(Action.E))
    walk = greedy_walk(walls, (0, 0), (3, 3), greedy)  # east along row 0 into the grid's edge
    assert walk.kind == "blocked" and walk.cell == (0, 3) and walk.action == Action.E
    assert walk.path == ((0, 0), (0, 1), (0, 2), (0, 3))
    greedy[1, 0] = Action.S  # (1, 0) and (2, 0) send the agent to each other
    greedy[2, 0] = Action.N
    walk = greedy_walk(walls, (1, 0), (3, 3), greedy)
    assert walk.kind == "loop" and set(walk.loop) == {(1, 0), (2, 0)}
    greedy = np.full((4, 4), int(Action.SE))
    greedy[0, 0] = Action.E
    greedy[0, 1] = Action.S  # into the wall at (1, 1)
    walk = greedy_walk(walls, (0, 0), (3, 3), greedy)
    assert walk.kind == "blocked" and walk.cell == (0, 1) and walk.action == Action.S
    greedy[0, 1] = Action.E
    greedy[1, 3] = Action.S  # (0, 2) SE to (1, 3), then south to the goal
    greedy[2, 3] = Action.S
    walk = greedy_walk(walls, (0, 0), (3, 3), greedy)
    assert walk.kind == "goal" and walk.path[-1] == (3, 3) and len(walk.path) == 6


def test_only_a_wide_gap_after_a_full_window_needs_explaining():
    assert needs_explaining(98.0, 0.0, episodes=150, window=100)
    assert not needs_explaining(98.0, 98.0 - GAP_POINTS + 1, episodes=150, window=100)
    assert not needs_explaining(98.0, 0.0, episodes=60, window=100)  # a rate over 60 episodes
    assert not needs_explaining(None, 0.0, episodes=150, window=100)


@pytest.mark.parametrize("preset", ["classroom", "paper"])
def test_train_reaches_a_preset_by_name(tmp_path, preset):
    import yaml
    from inprocess import run_main
    from test_cli_agents import ENV01, SMALL

    out = tmp_path / preset
    result = run_main(
        "train", str(ENV01), "--preset", preset, "--episodes", "2", "--test-episodes", "0",
        "--out", str(out), "--quiet", *SMALL,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    saved = AgentConfig.from_dict(yaml.safe_load((out / "run.yaml").read_text())["config"])
    assert saved == preset_config(preset, episodes=2, **parse_overrides(SMALL[1::2]))


def test_a_flag_and_a_config_file_win_over_the_preset(tmp_path):
    from types import SimpleNamespace

    from app.commands.common import config_from_args

    args = SimpleNamespace(
        preset="classroom", set=["gamma=0.9"], episodes=None, obs=None, algo=None, config=None
    )
    assert config_from_args(args) == preset_config("classroom", gamma=0.9)
    args.obs = "position"  # a flag wins over the preset's obs; its other settings stay
    assert config_from_args(args) == preset_config("classroom", gamma=0.9, obs="position")
    settings = tmp_path / "s.yaml"
    settings.write_text("obs: local\n")
    args.obs, args.config = None, str(settings)
    assert config_from_args(args).obs == "local" and config_from_args(args).gamma == 0.9
    args.preset = "nope"
    with pytest.raises(AgentError, match="unknown preset 'nope'; use one of paper, classroom"):
        config_from_args(args)
