"""The sequential protocol's carry: one agent through the mazes in turn (paper Section 4.1)."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from agents.errors import AgentError
from agents.learning.carry import CARRY_NAME, read_carry_file, save_carry
from agents.learning.config import AgentConfig
from agents.learning.trainer import Trainer
from agents.runs.folder import load_run_carry
from sim.maze import Maze

from conftest import ROOT

PAPER = ROOT / "saves" / "mazes" / "paper"


def _config(**overrides):
    base = dict(episodes=6, hidden=16, batch_size=8, learning_starts=8, max_steps=60)
    return AgentConfig.for_algo("ddqna", **{**base, **overrides})


def _strip(rows):
    return [{k: v for k, v in row.items() if k != "seconds"} for row in rows]


def _first_stage(seeds, episodes):
    """Two runs on two different mazes (so different update counts), stacked, carries kept."""
    mazes = [Maze.load(PAPER / "env-01.yaml"), Maze.load(PAPER / "env-03.yaml")]
    configs = [_config(episodes=n) for n in episodes]
    trainer = Trainer(mazes, configs, seeds, keep_carries=True)
    trainer.run_to_end()
    return [trainer.carry(k) for k in range(2)]


def test_a_carried_run_learns_the_same_alone_and_in_a_stack():
    carries = _first_stage([3, 4], [5, 9])
    steps = [c.network["adam_step"] for c in carries]
    assert steps[0] != steps[1]  # the stack has to keep one Adam step count per run
    maze = Maze.load(PAPER / "env-02.yaml")
    stacked = Trainer([maze, maze], [_config(), _config()], [3, 4], starts=carries)
    stacked.run_to_end()
    for k in range(2):
        alone = Trainer([maze], [_config()], [3 + k], starts=[carries[k]])
        alone.run_to_end()
        assert _strip(alone.runs[0].history) == _strip(stacked.runs[k].history)
        a, b = alone.weights(0), stacked.weights(k)
        assert all(torch.equal(a[name], b[name]) for name in a)


def test_a_stack_of_differently_carried_runs_resumes_bit_for_bit_from_a_checkpoint(tmp_path):
    """A later stage of the sequential protocol: the runs carry replay memories of different
    sizes and different Adam step counts; stopped halfway and resumed, they end as if never stopped."""
    from agents.learning.checkpoint import load_checkpoint, save_checkpoint

    carries = _first_stage([3, 4], [5, 9])
    maze = Maze.load(PAPER / "env-02.yaml")

    def stage():
        return Trainer([maze, maze], [_config(), _config()], [3, 4], starts=carries)

    whole = stage()
    whole.run_to_end()
    stopped = stage()
    assert not stopped.replay.aligned and stopped.learner.run_steps is not None
    while min(run.episode for run in stopped.runs) < 3:
        stopped.step()
    save_checkpoint(stopped, tmp_path)
    resumed = stage()
    load_checkpoint(resumed, tmp_path)
    resumed.run_to_end()
    for k in range(2):
        assert _strip(resumed.runs[k].history) == _strip(whole.runs[k].history)
        a, b = resumed.weights(k), whole.weights(k)
        assert all(torch.equal(a[name], b[name]) for name in a)


def _same_carry(a, b):
    assert a.source == b.source
    for key in ("params", "target", "exp_avg", "exp_avg_sq"):
        assert all(torch.equal(x, y) for x, y in zip(a.network[key], b.network[key]))
    assert a.network["adam_step"] == b.network["adam_step"]
    assert np.array_equal(a.replay["records"], b.replay["records"])
    assert (a.replay["position"], a.replay["size"]) == (b.replay["position"], b.replay["size"])


def test_a_run_that_finished_before_the_checkpoint_still_hands_on_after_resuming(tmp_path):
    """A stacked sequential stage stopped after one run finished: that run has left the
    stack, so what it hands on to its next maze must come back from the checkpoint (a
    study's job failed here, after training, with "a finished run's carry is kept only ...")."""
    from agents.learning.checkpoint import CHECKPOINT_NAME, load_checkpoint, save_checkpoint

    mazes = [Maze.load(PAPER / "env-01.yaml"), Maze.load(PAPER / "env-03.yaml")]

    def stage():
        return Trainer(mazes, [_config(episodes=3), _config(episodes=7)], [3, 4], keep_carries=True)

    whole = stage()
    whole.run_to_end()
    stopped = stage()
    while len(stopped.active) == 2:
        stopped.step()
    (training,) = stopped.active
    done = 1 - training  # finished and left the stack
    save_checkpoint(stopped, tmp_path)
    resumed = stage()
    load_checkpoint(resumed, tmp_path)
    resumed.run_to_end()
    for k in range(2):
        _same_carry(resumed.carry(k), whole.carry(k))

    data = torch.load(tmp_path / CHECKPOINT_NAME, weights_only=True)
    del data["carries"]  # as a checkpoint written before finished runs' carries were kept
    torch.save(data, tmp_path / CHECKPOINT_NAME)
    with pytest.raises(AgentError, match=f"holds no carry of run {done}, which had finished"):
        load_checkpoint(stage(), tmp_path)
    data["carries"] = {str(training): whole.carry(done).to_data()}
    torch.save(data, tmp_path / CHECKPOINT_NAME)
    with pytest.raises(AgentError, match="carries: must map finished runs"):
        load_checkpoint(stage(), tmp_path)


@pytest.mark.parametrize(
    "damage, complaint",
    [
        (lambda d: d["replay"]["sizes"].fill_(10**9), "replay sizes"),
        (lambda d: d["replay"]["positions"].fill_(-1), "replay position"),
        (lambda d: d["replay"].update(positions=d["replay"]["positions"][:1]), "replay positions"),
        (lambda d: d["learner"].update(run_steps=-d["learner"]["run_steps"] - 1), "run_steps"),
    ],
)
def test_a_damaged_checkpoint_of_differently_carried_runs_is_refused(tmp_path, damage, complaint):
    from agents.learning.checkpoint import CHECKPOINT_NAME, load_checkpoint, save_checkpoint

    carries = _first_stage([3, 4], [5, 9])
    maze = Maze.load(PAPER / "env-02.yaml")
    trainer = Trainer([maze, maze], [_config(), _config()], [3, 4], starts=carries)
    trainer.step()
    save_checkpoint(trainer, tmp_path)
    data = torch.load(tmp_path / CHECKPOINT_NAME, weights_only=True)
    damage(data)
    torch.save(data, tmp_path / CHECKPOINT_NAME)
    fresh = Trainer([maze, maze], [_config(), _config()], [3, 4], starts=carries)
    with pytest.raises(AgentError, match=complaint):
        load_checkpoint(fresh, tmp_path)


def test_what_is_carried_follows_the_settings():
    carry = _first_stage([0, 1], [4, 4])[0]
    maze = Maze.load(PAPER / "env-02.yaml")
    full = Trainer([maze], [_config()], [0], starts=[carry])
    assert full.replay.size == carry.replay["size"] > 0
    assert all(torch.equal(t[0], c) for t, c in zip(full.learner.target, carry.network["target"]))
    assert float(full.learner.optimizer.state[full.learner.params[0]]["step"]) == carry.network["adam_step"]
    assert full.runs[0].epsilon == 1.0  # epsilon starts afresh on every maze
    bare = Trainer(
        [maze], [_config(carry_replay=False, carry_target=False, carry_optimizer=False)], [0], starts=[carry]
    )
    assert bare.replay.size == 0
    assert all(torch.equal(t[0], p) for t, p in zip(bare.learner.target, carry.network["params"]))
    assert not any(bare.learner.optimizer.state.get(p) for p in bare.learner.params)
    assert all(torch.equal(p[0], c) for p, c in zip(bare.learner.params, carry.network["params"]))


def test_a_carried_run_does_not_start_from_scratch():
    carry = _first_stage([0, 1], [6, 6])[0]
    maze = Maze.load(PAPER / "env-02.yaml")
    carried = Trainer([maze], [_config()], [0], starts=[carry])
    fresh = Trainer([maze], [_config()], [0])
    assert not torch.equal(carried.learner.params[0], fresh.learner.params[0])
    carried.run_to_end()
    fresh.run_to_end()
    assert _strip(carried.runs[0].history) != _strip(fresh.runs[0].history)


def test_carry_file_round_trip_and_damage(tmp_path):
    carry = _first_stage([0, 1], [3, 3])[0]
    carry.source = "env-01__ddqna__s0"
    save_carry(tmp_path, carry)
    back = load_run_carry(tmp_path)
    assert back.source == carry.source
    assert all(torch.equal(a, b) for a, b in zip(back.network["params"], carry.network["params"]))
    assert np.array_equal(back.replay["records"], carry.replay["records"])
    data = torch.load(tmp_path / CARRY_NAME, weights_only=True)
    data["replay"]["size"] += 5  # no longer the number of records
    torch.save(data, tmp_path / CARRY_NAME)
    with pytest.raises(AgentError, match="replay memory is inconsistent"):
        read_carry_file(tmp_path / CARRY_NAME)
    (tmp_path / CARRY_NAME).write_bytes(b"not a torch file")
    with pytest.raises(AgentError, match="damaged or not a carry file"):
        read_carry_file(tmp_path / CARRY_NAME)


def test_overflowed_adam_moments_are_carried_and_nan_weights_refused(tmp_path):
    """A diverging run's second moment overflows float32; the next maze starts from it as is."""
    carry = _first_stage([0, 1], [3, 3])[0]
    carry.network["exp_avg_sq"][-2][0, 0] = float("inf")
    save_carry(tmp_path, carry)
    back = read_carry_file(tmp_path / CARRY_NAME)
    assert torch.isinf(back.network["exp_avg_sq"][-2][0, 0])
    carry.network["params"][0][0, 0] = float("nan")
    save_carry(tmp_path, carry)
    with pytest.raises(AgentError, match="params holds NaN or infinite values"):
        read_carry_file(tmp_path / CARRY_NAME)


def test_a_carry_of_another_network_is_refused():
    carry = _first_stage([0, 1], [2, 2])[0]
    maze = Maze.load(PAPER / "env-02.yaml")
    with pytest.raises(AgentError, match="does not fit"):
        Trainer([maze], [_config(hidden=8)], [0], starts=[carry])
