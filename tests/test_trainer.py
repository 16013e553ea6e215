"""Trainer.step(): action sources against paper Eq. 5, epsilon per episode, K runs in lockstep."""

from __future__ import annotations

import math

import pytest
import torch

from agents.learning.config import AgentConfig
from agents.learning.trainer import SOURCES, Trainer
from sim.maze import Maze

from conftest import ROOT

ENV01 = ROOT / "saves" / "mazes" / "paper" / "env-01.yaml"


def _source_counts(algo: str, steps: int, **overrides) -> dict[str, int]:
    cfg = AgentConfig.for_algo(
        algo, episodes=10**6, learning_starts=10**9, **overrides
    )  # no updates: sources only
    trainer = Trainer.single(Maze.load(ENV01), cfg, seed=3)
    counts = {s: 0 for s in SOURCES}
    for _ in range(steps):
        for result in trainer.step():
            counts[result.source] += 1
    return counts


@pytest.mark.parametrize("eps, p", [(0.3, 0.5), (0.1, 0.75), (0.6, 0.25)])
def test_source_frequencies_follow_eq5(eps, p):
    n = 3000
    counts = _source_counts("ddqna", n, epsilon_start=eps, epsilon_decay=1.0, guidance_p=p)
    expected = {"random": eps, "astar": (1 - eps) * p, "network": (1 - eps) * (1 - p)}
    for source, prob in expected.items():
        sd = math.sqrt(n * prob * (1 - prob))
        assert abs(counts[source] - n * prob) < 4.5 * sd, (source, counts, expected)


@pytest.mark.parametrize("algo", ["ddqn", "ddqn-star"])
def test_unguided_algorithms_never_take_astar(algo):
    counts = _source_counts(algo, 1500, epsilon_start=0.2, epsilon_decay=1.0)
    assert counts["astar"] == 0
    assert counts["random"] > 0 and counts["network"] > 0


def test_epsilon_decays_once_per_episode():
    cfg = AgentConfig.for_algo("ddqna", episodes=30, hidden=16, batch_size=8, learning_starts=8, max_steps=80)
    trainer = Trainer.single(Maze.load(ENV01), cfg, seed=0)
    trainer.run_to_end()
    history = trainer.runs[0].history
    assert len(history) == 30 and trainer.finished
    for i, row in enumerate(history):
        assert row["epsilon"] == pytest.approx(max(0.01, 0.9977**i))
        assert row["episode"] == i


def test_step_reports_what_happened():
    cfg = AgentConfig.for_algo("ddqna", episodes=5, hidden=16, batch_size=8, learning_starts=8, max_steps=80)
    trainer = Trainer.single(Maze.load(ENV01), cfg, seed=1)
    seen_end = False
    while not trainer.finished:
        (result,) = trainer.step()
        assert result.source in SOURCES and 0 <= result.action < 8
        assert result.reward == pytest.approx(sum(result.reward_terms.values()))
        if result.episode_done:
            seen_end = True
            assert result.reason in ("goal", "wall", "corner", "dynamic", "max_steps")
            assert result.record["steps"] == result.step
        else:
            assert result.reason is None
    assert seen_end and trainer.step() == []


@pytest.mark.slow
def test_batched_runs_match_separate_runs_exactly():
    """K runs stacked follow exactly the trajectories, and end with exactly the weights, they get alone."""
    mazes = [Maze.load(ROOT / "saves" / "mazes" / "paper" / f"env-0{i}.yaml") for i in (1, 2, 4)]
    configs = [
        AgentConfig.for_algo(algo, episodes=n, hidden=16, batch_size=8, learning_starts=8, max_steps=80)
        for algo, n in (("ddqna", 15), ("ddqn-star", 10), ("ddqna", 12))  # runs that leave the stack in turn
    ]
    stacked = Trainer(mazes, configs, [5, 6, 7])
    stacked.run_to_end()
    for k, (maze, cfg, seed) in enumerate(zip(mazes, configs, [5, 6, 7])):
        alone = Trainer.single(maze, cfg, seed)
        alone.run_to_end()
        strip = lambda rows: [{key: v for key, v in row.items() if key != "seconds"} for row in rows]  # noqa: E731
        assert strip(alone.runs[0].history) == strip(stacked.runs[k].history)
        a, b = alone.weights(0), stacked.weights(k)
        assert all(torch.equal(a[name], b[name]) for name in a)


def test_finished_runs_leave_the_stack():
    maze = Maze.load(ENV01)
    short = AgentConfig.for_algo(
        "ddqna", episodes=3, hidden=16, batch_size=8, learning_starts=8, max_steps=80
    )
    long = short.replace(episodes=20)
    trainer = Trainer([maze, maze], [short, long], [0, 1])
    while trainer.runs[0].episode < 3:
        trainer.step()
    assert trainer.active == [1] and trainer.learner.n_runs == 1
    trainer.run_to_end()
    assert len(trainer.runs[0].history) == 3 and len(trainer.runs[1].history) == 20
    assert trainer.weights(0)["layers.0.weight"].shape == (2, 16)


def test_guidance_p_change_applies_next_step():
    cfg = AgentConfig.for_algo(
        "ddqna", episodes=10**6, learning_starts=10**9, epsilon_start=0.0, epsilon_end=0.0, epsilon_decay=1.0
    )
    trainer = Trainer.single(Maze.load(ENV01), cfg, seed=0)
    trainer.set_guidance_p(0, 1.0)
    assert all(trainer.step()[0].source == "astar" for _ in range(50))
    trainer.set_guidance_p(0, 0.0)
    assert all(trainer.step()[0].source == "network" for _ in range(50))


@pytest.mark.parametrize("obs_kind", ["position", "local"])
def test_masked_network_actions_are_never_blocked(obs_kind):
    """With ``action_mask``, a network action never ends in a wall or corner collision (an
    untrained network, no exploration, no A*, no updates); unmasked, the same runs do. The
    mask is the static maze's, so the maze has no obstacles (an obstacle beside a diagonal is
    a corner the mask does not know)."""
    from sim.generate import generate_maze

    maze = generate_maze(10, 10, n_dynamic=0, seed=3)

    def endings(shield: bool) -> dict[str, int]:
        cfg = AgentConfig.for_algo(
            "ddqn-star",
            obs=obs_kind,
            action_mask=shield,
            blocked_move="collide",
            epsilon_start=0.0,
            epsilon_end=0.0,
            episodes=10**6,
            learning_starts=10**9,
            max_steps=50,
        )
        trainer = Trainer.single(maze, cfg, seed=4)
        counts: dict[str, int] = {}
        for _ in range(3000):
            for result in trainer.step():
                assert result.source == "network"
                if result.episode_done:
                    counts[result.reason] = counts.get(result.reason, 0) + 1
        return counts

    shielded, plain = endings(True), endings(False)
    assert shielded.get("wall", 0) == 0 and shielded.get("corner", 0) == 0 and sum(shielded.values()) > 0, (
        shielded
    )
    assert plain.get("wall", 0) + plain.get("corner", 0) > 0, plain


def test_guidance_decays_once_per_episode_when_asked():
    cfg = AgentConfig.for_algo("ddqna", episodes=50, guidance_decay=0.9, learning_starts=10**9, max_steps=80)
    trainer = Trainer.single(Maze.load(ENV01), cfg, seed=2)
    episodes = 0
    while episodes < 5:
        episodes += sum(r.episode_done for r in trainer.step())
    assert trainer.runs[0].guidance_p == pytest.approx(0.5 * 0.9**5)
    constant = Trainer.single(
        Maze.load(ENV01),
        AgentConfig.for_algo("ddqna", episodes=50, learning_starts=10**9, max_steps=80),
        seed=2,
    )
    for _ in range(100):
        constant.step()
    assert constant.runs[0].guidance_p == 0.5  # the paper's p stays put


def test_extending_a_finished_run_equals_training_longer():
    """ "Train N more episodes" in the GUI: 6 episodes then 4 more give the same run as 10 at once."""
    small = {"hidden": 16, "batch_size": 8, "learning_starts": 16}
    maze = Maze.load(ENV01)
    whole = Trainer.single(maze, AgentConfig.for_algo("ddqna", episodes=10, **small), seed=5)
    whole.run_to_end()
    parts = Trainer.single(maze, AgentConfig.for_algo("ddqna", episodes=6, **small), seed=5)
    parts.run_to_end()
    assert parts.finished
    parts.extend(0, 4)
    assert not parts.finished and parts.runs[0].config.episodes == 10
    parts.run_to_end()
    strip = lambda rows: [{k: v for k, v in r.items() if k != "seconds"} for r in rows]  # noqa: E731
    assert strip(parts.runs[0].history) == strip(whole.runs[0].history)
    for key, value in whole.weights(0).items():
        assert torch.equal(parts.weights(0)[key], value), key


@pytest.mark.parametrize("planner", ["static", "replan"])
def test_guided_moves_come_from_the_chosen_planner(make_maze, planner):
    """Every guided step (p = 1, no exploration) takes ``guided_action``'s move: the static
    table walks into the obstacle's reach, ``astar-replan`` keeps out of it."""
    from agents.baselines.planners import AStarReplanPolicy
    from agents.learning.trainer import guided_action

    maze = make_maze(["S....", ".....", "..O..", ".....", "....G"])
    cfg = AgentConfig.for_algo(
        "ddqna",
        guidance_p=1.0,
        epsilon_start=0.0,
        epsilon_end=0.0,
        episodes=2,
        hidden=8,
        max_steps=40,
        guidance_planner=planner,
    )
    trainer = Trainer.single(maze, cfg, seed=0)
    env = trainer.runs[0].env
    first = guided_action(env, planner)
    static, replan = env.guidance.action(env.agent), AStarReplanPolicy().act(None, env)
    assert first == (replan if planner == "replan" else static) and static != replan
    entered_danger = False
    while not trainer.finished:
        expected = guided_action(env, planner)
        danger = set(env.obstacle_cells) | set(env.obstacle_next_cells())
        (result,) = trainer.step()
        assert result.source == "astar" and result.action == expected
        entered_danger |= result.cell_after in danger and result.reason != "goal"
        env = trainer.runs[0].env
    assert entered_danger == (planner == "static")


def test_an_unknown_guidance_planner_is_refused():
    from agents.errors import AgentError

    with pytest.raises(AgentError, match="guidance_planner must be one of static, replan"):
        AgentConfig.for_algo("ddqna", guidance_planner="dijkstra")
