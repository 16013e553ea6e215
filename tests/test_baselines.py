"""PPO / A2C baselines: the episode-count stop, determinism, tensors-only weights, testing."""

from __future__ import annotations

import pickle
from pathlib import Path

import numpy as np
import pytest
import torch

from agents.baselines.sb3 import (
    BaselineError,
    EpisodeLimitCallback,
    Sb3Policy,
    load_sb3_policy,
    policy_state,
    train_sb3,
)
from agents.runs.evaluate import evaluate
from infra.tensorfile import save_weights
from sim.maze import Maze

ROOT = Path(__file__).resolve().parents[1]
ENV01 = ROOT / "saves" / "mazes" / "paper" / "env-01.yaml"
RECORD_KEYS = ("episode", "steps", "reward", "reason", "visited_pct", "seconds")


@pytest.fixture(scope="module")
def maze():
    return Maze.load(ENV01)


def no_seconds(records):
    return [{k: v for k, v in r.items() if k != "seconds"} for r in records]


def standard_return(record, max_steps=1000):
    """What the standard reward must sum to for an episode of this length and end."""
    steps, reason = record["steps"], record["reason"]
    if reason == "max_steps":
        return -1.0 * steps
    return -1.0 * (steps - 1) + (100.0 if reason == "goal" else -100.0)


@pytest.mark.parametrize("algo", ["ppo", "a2c"])
def test_records_exact_count_and_standard_reward(maze, algo):
    result = train_sb3(algo, maze, episodes=20, seed=3, n_envs=4, max_steps=60)
    assert len(result.episodes) == 20
    assert [r["episode"] for r in result.episodes] == list(range(1, 21))
    for record in result.episodes:
        assert tuple(record) == RECORD_KEYS
        assert record["reward"] == pytest.approx(standard_return(record))
        # an episode's time runs from its own reset, inside the training's wall time
        assert 0 < record["visited_pct"] <= 100 and 0 < record["seconds"] <= result.wall_seconds
        assert record["reason"] in ("goal", "wall", "corner", "dynamic", "max_steps")
    assert result.env_steps >= sum(r["steps"] for r in result.episodes)
    assert result.env_steps % 4 == 0  # whole vector steps
    assert result.wall_seconds > 0 and result.steps_per_second > 0
    assert result.n_envs == 4 and result.algo == algo


def test_callback_stops_at_exact_count_with_simultaneous_ends(maze):
    """Eight envs ending on the same vector step: the record count is still exact."""

    class FakeVec:
        num_envs = 8

    class FakeModel:
        def get_env(self):
            return FakeVec()

    cb = EpisodeLimitCallback(10, maze)
    cb.model = FakeModel()
    cb._on_training_start()
    info = {"steps": 1, "visited": 1, "reason": "wall"}
    dones = np.ones(8, dtype=bool)
    cb.locals = {"rewards": np.full(8, -100.0), "dones": dones, "infos": [info] * 8}
    assert cb._on_step() is True and len(cb.records) == 8
    assert cb._on_step() is False and len(cb.records) == 10  # 6 surplus ends dropped
    assert [r["episode"] for r in cb.records] == list(range(1, 11))


@pytest.mark.parametrize("algo", ["ppo", "a2c"])
@pytest.mark.parametrize("n_envs,episodes", [(1, 7), (8, 13)])
def test_training_stops_at_requested_episode_count(maze, algo, n_envs, episodes):
    result = train_sb3(algo, maze, episodes=episodes, seed=0, n_envs=n_envs, max_steps=60)
    assert len(result.episodes) == episodes
    # the run stopped on the vector step that completed the last recorded episode:
    # at most n_envs - 1 other episodes ended unrecorded, and none after
    vector_steps = result.env_steps // n_envs
    assert vector_steps <= sum(r["steps"] for r in result.episodes)
    if n_envs == 1:  # one env: training stopped on the very step that ended the last episode
        assert result.env_steps == sum(r["steps"] for r in result.episodes)


@pytest.mark.slow
@pytest.mark.parametrize("algo,episodes,n_envs", [("ppo", 200, 1), ("a2c", 60, 2)])
def test_same_seed_same_training(maze, algo, episodes, n_envs):
    """Same seed -> same per-episode records and weights, across gradient updates."""
    a = train_sb3(algo, maze, episodes=episodes, seed=11, n_envs=n_envs, max_steps=30)
    b = train_sb3(algo, maze, episodes=episodes, seed=11, n_envs=n_envs, max_steps=30)
    assert a.updates > 0  # PPO's first update needs a full 2048-step rollout
    assert no_seconds(a.episodes) == no_seconds(b.episodes)
    assert a.env_steps == b.env_steps and a.updates == b.updates
    for (ka, ta), (kb, tb) in zip(a.model.policy.state_dict().items(), b.model.policy.state_dict().items()):
        assert ka == kb and torch.equal(ta, tb)
    # another seed: other weights from the first update on (PPO's 200 episodes make 3610 steps
    # with seed 11, so one 2048-step rollout and its update; fewer may stop short of it)
    c = train_sb3(algo, maze, episodes=episodes, seed=12, n_envs=n_envs, max_steps=30)
    assert c.updates > 0
    assert not all(
        torch.equal(x, y)
        for x, y in zip(a.model.policy.state_dict().values(), c.model.policy.state_dict().values())
    )


def test_max_steps_truncates_training_episodes(maze):
    result = train_sb3("a2c", maze, episodes=30, seed=0, n_envs=2, max_steps=3)
    assert all(r["steps"] <= 3 for r in result.episodes)
    assert all(r["reason"] != "max_steps" or r["steps"] == 3 for r in result.episodes)


def test_progress_called_per_episode(maze):
    seen = []
    train_sb3("ppo", maze, episodes=5, seed=0, n_envs=2, max_steps=60, progress=seen.append)
    assert [r["episode"] for r in seen] == [1, 2, 3, 4, 5]


def test_unknown_algo_and_bad_counts(maze):
    with pytest.raises(BaselineError, match="ppo"):
        train_sb3("dqn", maze, episodes=5, seed=0)
    with pytest.raises(BaselineError):
        train_sb3("ppo", maze, episodes=0, seed=0)


@pytest.mark.parametrize("algo", ["ppo", "a2c"])
def test_weights_are_tensors_only_and_reload_to_the_same_policy(tmp_path, maze, algo):
    result = train_sb3(algo, maze, episodes=20, seed=5, n_envs=2, max_steps=60)
    path = tmp_path / "model.pt"
    save_weights(path, policy_state(result.model))  # as a run folder's model.pt is written
    raw = torch.load(path, weights_only=True)
    assert type(raw) is dict and raw and all(isinstance(v, torch.Tensor) for v in raw.values())
    assert [p.name for p in tmp_path.iterdir()] == ["model.pt"]  # atomic: no temp file left

    original = Sb3Policy(result.model)
    loaded = load_sb3_policy(algo, maze, path)
    cells = np.array([[r / 9, c / 9] for r in range(10) for c in range(10)], dtype=np.float32)
    for obs in cells:
        expected, _ = result.model.predict(obs, deterministic=True)
        assert original.act(obs, None) == int(expected) == loaded.act(obs, None)
    a = evaluate(original, maze, episodes=5, seed=0, algo=algo, reward="standard", max_steps=60)
    b = evaluate(loaded, maze, episodes=5, seed=0, algo=algo, reward="standard", max_steps=60)
    assert no_seconds(a.episodes) == no_seconds(b.episodes)


class _Boom:
    def __init__(self, target):
        self.target = target

    def __reduce__(self):
        return (Path.touch, (Path(self.target),))


def test_load_refuses_pickled_code_and_wrong_shapes(tmp_path, maze):
    evil = tmp_path / "evil.pt"
    marker = tmp_path / "pwned"
    with open(evil, "wb") as handle:
        pickle.dump({"policy": _Boom(str(marker))}, handle, protocol=2)
    with pytest.raises(BaselineError, match="evil.pt"):
        load_sb3_policy("ppo", maze, evil)
    assert not marker.exists()

    with pytest.raises(BaselineError, match="missing"):
        load_sb3_policy("ppo", maze, tmp_path / "missing.pt")

    a2c = train_sb3("a2c", maze, episodes=3, seed=0, n_envs=1, max_steps=60)
    save_weights(tmp_path / "a2c.pt", policy_state(a2c.model))
    state = torch.load(tmp_path / "a2c.pt", weights_only=True)
    state[next(iter(state))] = torch.zeros(3, 3)
    torch.save(state, tmp_path / "bad_shape.pt")
    with pytest.raises(BaselineError, match="do not fit"):
        load_sb3_policy("a2c", maze, tmp_path / "bad_shape.pt")
    torch.save([torch.zeros(2)], tmp_path / "list.pt")
    with pytest.raises(BaselineError, match="dict of tensors"):
        load_sb3_policy("a2c", maze, tmp_path / "list.pt")
