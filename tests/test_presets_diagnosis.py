"""The named presets (``classroom``, ``paper``) and the greedy-walk diagnosis, without a window."""

from __future__ import annotations

import numpy as np
import pytest

from agents.errors import AgentError
from agents.learning.config import AgentConfig, parse_overrides
from agents.learning.diagnosis import (
    FAILING_RATE,
    GAP_POINTS,
    Collisions,
    GreedyWalk,
    collisions_of,
    diagnose,
    greedy_walk,
    needs_explaining,
)
from agents.learning.presets import (
    PRESETS,
    app_default,
    beyond_paper,
    preset_config,
    preset_of,
)
from agents.runs.shipped import SEEING_AGENT, preset_start, start_of
from sim.constants import Action


def test_the_paper_preset_is_the_papers_ddqna_and_classroom_goes_beyond_it():
    paper = preset_config("paper")
    assert paper == AgentConfig.for_algo("ddqna")
    classroom = preset_config("classroom")
    assert beyond_paper(classroom) == {
        k: v
        for k, v in PRESETS["classroom"].items()
        if k not in ("algo", "episodes") and getattr(paper, k) != v
    }
    # the classroom default is the seeing recipe, trained on the one maze from the shipped seeing agent
    assert classroom.obs == "local" and classroom.action_mask and classroom.mask_obstacles
    assert classroom.mask_risk == "reach-shortest"
    assert classroom.episodes == 200 and classroom.epsilon_start == 0.1
    assert preset_start("classroom") == SEEING_AGENT and preset_start("paper") is None
    assert start_of(classroom.replace(learning_rate=1e-3, episodes=50)) == SEEING_AGENT  # same network
    assert start_of(classroom.replace(hidden=16)) is None and start_of(paper) is None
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


def test_a_failing_test_or_a_wide_gap_after_a_full_window_needs_explaining():
    assert needs_explaining(98.0, 0.0, episodes=150, window=100)
    assert needs_explaining(None, FAILING_RATE - 1, episodes=0, window=100)  # failing: at any episode
    assert needs_explaining(23.0, 0.0, episodes=650, window=100)  # a 23-point gap, but the test fails
    assert needs_explaining(98.0, 60.0, episodes=150, window=100)  # passing half, 38 points under
    assert not needs_explaining(98.0, 98.0 - GAP_POINTS + 1, episodes=150, window=100)
    assert not needs_explaining(98.0, 60.0, episodes=60, window=100)  # a gap over 60 episodes
    assert not needs_explaining(None, FAILING_RATE, episodes=150, window=100)
    assert not needs_explaining(None, None, episodes=150, window=100)


def test_collisions_are_summed_up_where_most_test_episodes_met_an_obstacle():
    patrol = {"reason": "dynamic", "steps": 14, "cell": (6, 5), "motion": "patrol"}
    hits = collisions_of([patrol] * 10)
    assert hits == Collisions(10, 10, "patrol", (6, 5), 10, (14,) * 10)
    walker = {"reason": "dynamic", "steps": 4, "cell": (2, 2), "motion": "random_walk"}
    endings = [patrol] * 3 + [walker] + [{"reason": "goal", "steps": 30, "cell": (9, 9), "motion": None}] * 6
    hits = collisions_of(endings)
    assert (hits.episodes, hits.hits, hits.motion, hits.cell, hits.at_cell) == (10, 4, "patrol", (6, 5), 3)
    assert collisions_of(endings[4:]) is None
    walk = GreedyWalk("goal", (9, 9))
    assert diagnose(walk, endings).kind == "obstacle"  # the 4 failed episodes all hit an obstacle
    limit = {"reason": "max_steps", "steps": 1000, "cell": (0, 3), "motion": None}
    found = diagnose(GreedyWalk("blocked", (0, 3), int(Action.E)), [walker] + [limit] * 9)
    assert found.kind == "blocked" and found.collisions is None  # most failed at the step limit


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


@pytest.mark.slow
def test_train_preset_classroom_starts_from_the_shipped_seeing_agent(tmp_path):
    import yaml
    from inprocess import run_main
    from test_cli_agents import ENV01

    out = tmp_path / "classroom"
    result = run_main(
        "train", str(ENV01), "--preset", "classroom", "--episodes", "1", "--test-episodes", "0",
        "--eval-every", "0", "--out", str(out), "--quiet",
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    header = yaml.safe_load((out / "run.yaml").read_text())
    assert header["started_from"] == str(SEEING_AGENT)
    assert AgentConfig.from_dict(header["config"]) == preset_config("classroom", episodes=1)


def test_a_flag_and_a_config_file_win_over_the_preset(tmp_path):
    from types import SimpleNamespace

    from app.commands.common import config_from_args

    args = SimpleNamespace(
        preset="classroom", set=["gamma=0.9"], episodes=None, obs=None, algo=None, config=None
    )
    assert config_from_args(args) == preset_config("classroom", gamma=0.9)
    args.episodes = 50  # a flag wins over the preset's episodes; its other settings stay
    assert config_from_args(args) == preset_config("classroom", gamma=0.9, episodes=50)
    settings = tmp_path / "s.yaml"
    settings.write_text("hidden: 64\n")
    args.episodes, args.config = None, str(settings)
    assert config_from_args(args).hidden == 64 and config_from_args(args).gamma == 0.9
    assert config_from_args(args).obs == "local"  # the preset's, under the file
    args.preset = "nope"
    with pytest.raises(AgentError, match="unknown preset 'nope'; use one of paper, classroom"):
        config_from_args(args)
