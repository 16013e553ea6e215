"""The stacked Q network, the replay buffer and the Double DQN update."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from agents.learning.config import AgentConfig
from agents.learning.ddqn import StackedDoubleDQN
from agents.learning.network import dropout_masks, init_run_params, q_forward, stack_params
from agents.learning.replay import ReplaySample, StackedReplayBuffer


def test_stacked_forward_equals_each_run_alone():
    per_run = [init_run_params(2, 16, seed) for seed in range(3)]
    x = torch.rand(3, 5, 2)
    stacked = q_forward(stack_params(per_run), x)
    for k in range(3):
        alone = q_forward(stack_params([per_run[k]]), x[k : k + 1])
        assert torch.allclose(stacked[k], alone[0], atol=1e-6)


def test_init_depends_on_seed_only():
    a, b, c = init_run_params(2, 8, 5), init_run_params(2, 8, 5), init_run_params(2, 8, 6)
    assert all(torch.equal(x, y) for x, y in zip(a, b))
    assert not torch.equal(a[0], c[0])


def test_dropout_masks_rate_and_scale():
    masks = dropout_masks([np.random.default_rng(i) for i in range(4)], (64, 128), 0.1, 3)
    assert masks[0].shape == (4, 64, 128)
    values = torch.cat([m.flatten() for m in masks])
    kept = (values > 0).float().mean().item()
    assert abs(kept - (1 - 26 / 256)) < 0.01
    assert torch.allclose(values[values > 0], torch.tensor(256 / 230))
    assert dropout_masks([np.random.default_rng(0)], (2, 2), 0.0, 3) == []
    # run k's masks depend only on its own generator
    alone = dropout_masks([np.random.default_rng(7)], (5, 6), 0.1, 3)
    stacked = dropout_masks([np.random.default_rng(1), np.random.default_rng(7)], (5, 6), 0.1, 3)
    assert all(torch.equal(a[0], b[1]) for a, b in zip(alone, stacked))


def test_replay_ring_wraps_and_samples_per_run():
    buf = StackedReplayBuffer(2, 4, 1)
    for i in range(6):
        buf.add(
            np.full((2, 1), i), np.array([i, i]), np.array([i, -i]), np.full((2, 1), i + 1), np.array([0, 1])
        )
    assert buf.size == 4 and buf.position == 2
    assert sorted(buf.obs[0, :, 0].tolist()) == [2, 3, 4, 5]
    sample = buf.sample([np.random.default_rng(1), np.random.default_rng(2)], 8)
    assert sample.obs.shape == (2, 8, 1)
    assert np.all(sample.rewards[1] == -sample.obs[1, :, 0])
    buf.keep([1])
    assert buf.obs.shape == (1, 4, 1)


def _manual_target(learner, batch, gamma):
    """Double DQN target written out per transition (docs/algorithm.md, section 5)."""
    out = np.zeros_like(batch.rewards)
    online = learner.q_values(batch.next_obs)
    with torch.no_grad():
        target = q_forward(learner.target, torch.from_numpy(batch.next_obs)).numpy()
    for k in range(batch.rewards.shape[0]):
        for i in range(batch.rewards.shape[1]):
            a_star = int(np.argmax(online[k, i]))
            out[k, i] = batch.rewards[k, i] + gamma * (1 - batch.terminated[k, i]) * target[k, i, a_star]
    return out


def test_double_dqn_loss_matches_the_written_out_target():
    cfg = AgentConfig.for_algo("ddqna", hidden=8, dropout=0.0, batch_size=6)
    learner = StackedDoubleDQN(2, cfg, [0, 1])
    with torch.no_grad():  # make the target network differ from the online one
        for t in learner.target:
            t.add_(0.3)
    rng = np.random.default_rng(0)
    batch = ReplaySample(
        rng.random((2, 6, 2), dtype=np.float32),
        rng.integers(8, size=(2, 6)),
        rng.normal(size=(2, 6)).astype(np.float32),
        rng.random((2, 6, 2), dtype=np.float32),
        np.array([[1, 0, 0, 1, 0, 0], [0, 0, 0, 0, 0, 1]], dtype=np.float32),
    )
    y = _manual_target(learner, batch, cfg.gamma)
    q = learner.q_values(batch.obs)
    expected = np.array([np.mean((q[k, np.arange(6), batch.actions[k]] - y[k]) ** 2) for k in range(2)])
    losses = learner.update(batch)
    assert np.allclose(losses, expected, rtol=1e-5)


def _manual_dqn_target(learner, batch, gamma):
    """DQN's target (Mnih et al. 2015) written out per transition: the target network's max."""
    out = np.zeros_like(batch.rewards)
    with torch.no_grad():
        target = q_forward(learner.target, torch.from_numpy(batch.next_obs)).numpy()
    for k in range(batch.rewards.shape[0]):
        for i in range(batch.rewards.shape[1]):
            out[k, i] = batch.rewards[k, i] + gamma * (1 - batch.terminated[k, i]) * max(target[k, i])
    return out


def test_dqn_loss_matches_the_written_out_dqn_target_not_the_double_one():
    cfg = AgentConfig.for_algo("dqn", hidden=8, dropout=0.0, batch_size=6)
    assert (cfg.reward, cfg.guidance_p) == ("standard", 0.0)
    learner = StackedDoubleDQN(2, cfg, [0, 1])
    with torch.no_grad():  # a target network far from the online one: the two targets part
        for t in learner.target:
            t.mul_(-1.5).add_(0.3)
    rng = np.random.default_rng(0)
    batch = ReplaySample(
        rng.random((2, 6, 2), dtype=np.float32),
        rng.integers(8, size=(2, 6)),
        rng.normal(size=(2, 6)).astype(np.float32),
        rng.random((2, 6, 2), dtype=np.float32),
        np.array([[1, 0, 0, 1, 0, 0], [0, 0, 0, 0, 0, 1]], dtype=np.float32),
    )
    y_dqn, y_double = _manual_dqn_target(learner, batch, cfg.gamma), _manual_target(learner, batch, cfg.gamma)
    assert not np.allclose(y_dqn, y_double) and np.all(y_dqn >= y_double - 1e-6)  # max >= any pick
    q = learner.q_values(batch.obs)
    expected = np.array([np.mean((q[k, np.arange(6), batch.actions[k]] - y_dqn[k]) ** 2) for k in range(2)])
    losses = learner.update(batch)
    assert np.allclose(losses, expected, rtol=1e-5)


def test_dqn_and_double_dqn_runs_never_share_a_stack():
    from agents.errors import AgentError
    from agents.learning.ddqn import check_stackable

    with pytest.raises(AgentError, match="share one DQN target"):
        check_stackable([AgentConfig.for_algo("ddqn"), AgentConfig.for_algo("dqn")])


def test_a_truncated_step_is_stored_and_learned_as_not_terminated():
    """A ``max_steps`` step goes into the replay with ``terminated = 0``, and ``learner.update``
    on it bootstraps: its loss is the one of the target that keeps ``gamma * Q_target``."""
    from agents.learning.trainer import Trainer
    from sim.maze import Maze

    from conftest import ROOT

    cfg = AgentConfig.for_algo(
        "ddqna", hidden=8, batch_size=4, learning_starts=10**9, max_steps=3, episodes=2, dropout=0.0
    )
    trainer = Trainer.single(Maze.load(ROOT / "saves" / "mazes" / "paper" / "env-01.yaml"), cfg, seed=0)
    results = [trainer.step()[0] for _ in range(3)]
    assert results[-1].reason == "max_steps" and trainer.replay.terminated[0, 2] == 0.0
    i = np.array([[2, 2, 2, 2]])
    batch = ReplaySample(
        trainer.replay.obs[:, i[0]],
        trainer.replay.actions[:, i[0]],
        trainer.replay.rewards[:, i[0]],
        trainer.replay.next_obs[:, i[0]],
        trainer.replay.terminated[:, i[0]],
    )
    learner = trainer.learner
    y = _manual_target(learner, batch, cfg.gamma)
    q_taken = learner.q_values(batch.obs)[0, np.arange(4), batch.actions[0]]
    assert not np.allclose(y, batch.rewards), "the bootstrap term is kept"
    loss = learner.update(batch)[0]
    assert np.isclose(loss, np.mean((q_taken - y[0]) ** 2), rtol=1e-5)


def test_terminated_zeroes_bootstrap_but_truncation_does_not():
    """``learner.update`` on one transition: a terminated step's loss is ``(Q - r)^2``, a
    truncated (not terminated) step's keeps ``gamma * Q_target(s', argmax_a Q_online(s', a))``."""
    cfg = AgentConfig.for_algo("ddqna", hidden=8, dropout=0.0, batch_size=1, gamma=0.5)
    obs = np.zeros((1, 1, 2), np.float32)
    nxt = np.ones((1, 1, 2), np.float32)
    losses = {}
    for terminated in (1.0, 0.0):
        learner = StackedDoubleDQN(2, cfg, [0])  # the same seed: the same weights for both cases
        with torch.no_grad():  # a target network apart from the online one, so the bootstrap shows
            for t in learner.target:
                t.add_(0.3)
        with torch.no_grad():
            q_taken = q_forward(learner.params, torch.from_numpy(obs))[0, 0, 0].item()
            a_star = int(q_forward(learner.params, torch.from_numpy(nxt))[0, 0].argmax())
            q_next = q_forward(learner.target, torch.from_numpy(nxt))[0, 0, a_star].item()
        assert abs(q_next) > 1e-3
        batch = ReplaySample(
            obs,
            np.zeros((1, 1), np.int64),
            np.ones((1, 1), np.float32),
            nxt,
            np.full((1, 1), terminated, np.float32),
        )
        y = 1.0 if terminated else 1.0 + 0.5 * q_next
        losses[terminated] = learner.update(batch)[0]
        assert np.isclose(losses[terminated], (q_taken - y) ** 2, rtol=1e-5), terminated
    assert not np.isclose(losses[1.0], losses[0.0])


def test_target_copied_every_n_updates():
    cfg = AgentConfig.for_algo("ddqna", hidden=8, batch_size=4, target_update_every=3)
    learner = StackedDoubleDQN(2, cfg, [0])
    rng = np.random.default_rng(0)
    batch = ReplaySample(
        rng.random((1, 4, 2), dtype=np.float32),
        rng.integers(8, size=(1, 4)),
        np.ones((1, 4), np.float32),
        rng.random((1, 4, 2), dtype=np.float32),
        np.zeros((1, 4), np.float32),
    )
    before = learner.target[0].clone()
    learner.update(batch)
    learner.update(batch)
    assert torch.equal(learner.target[0], before)
    learner.update(batch)
    assert torch.equal(learner.target[0], learner.params[0].detach())


def optimizer_step(self, grads):
    """A learner's ``_adam_step`` through ``torch.optim.Adam.step``: the reference for the functional call."""
    for p, g in zip(self.params, grads):
        p.grad = g
    self.optimizer.step()
    self.optimizer.zero_grad(set_to_none=True)


def test_adam_step_equals_torch_optimizer_step_bit_for_bit():
    """The functional fused Adam call gives exactly what ``torch.optim.Adam.step`` gives."""
    cfg = AgentConfig.for_algo("ddqna", hidden=16, batch_size=8)
    ours = StackedDoubleDQN(3, cfg, [0, 1])
    reference = StackedDoubleDQN(3, cfg, [0, 1])

    rng = np.random.default_rng(5)
    for _ in range(25):
        batch = ReplaySample(
            rng.random((2, 8, 3), dtype=np.float32),
            rng.integers(8, size=(2, 8)),
            rng.normal(size=(2, 8)).astype(np.float32) * 50,
            rng.random((2, 8, 3), dtype=np.float32),
            (rng.random((2, 8)) < 0.2).astype(np.float32),
        )
        ours.update(batch)
        grads = None

        def capture(self, g):  # the reference learner applies the same gradients through Optimizer.step
            nonlocal grads
            grads = g
            optimizer_step(self, g)

        reference._adam_step = capture.__get__(reference)
        reference.update(batch)
        assert grads is not None
    for a, b in zip(ours.params, reference.params):
        assert torch.equal(a, b)
    steps = [ours.optimizer.state[p]["step"].item() for p in ours.params]
    assert steps == [25.0] * len(ours.params)  # the optimizer state advanced (checkpoints save it)


@pytest.mark.parametrize("obs_kind", ["position", "local"])
def test_masked_target_never_bootstraps_from_a_blocked_move(obs_kind):
    """With ``action_mask``, the online argmax in the Double DQN target skips the moves the
    stored next-state mask forbids; unmasked, it may pick them."""
    from sim.env import observation_size

    dim = observation_size(obs_kind)
    cfg = AgentConfig.for_algo("ddqna", hidden=8, dropout=0.0, batch_size=4, obs=obs_kind, action_mask=True)
    learner = StackedDoubleDQN(dim, cfg, [0])
    rng = np.random.default_rng(1)
    next_obs = rng.random((1, 4, dim), dtype=np.float32)
    obs = rng.random((1, 4, dim), dtype=np.float32)
    next_mask = (rng.random((1, 4, 8)) < 0.5).astype(np.int8)
    next_mask[0, 0] = 0  # a boxed-in cell: plain argmax
    batch = ReplaySample(
        obs,
        np.zeros((1, 4), np.int64),
        np.zeros((1, 4), np.float32),
        next_obs,
        np.zeros((1, 4), np.float32),
        next_mask,
    )
    blocked = next_mask[0] == 0
    with torch.no_grad():
        online = q_forward(learner.params, torch.from_numpy(next_obs)).numpy()[0]
        target = q_forward(learner.target, torch.from_numpy(next_obs)).numpy()[0]
    free_best = [
        int(np.argmax(np.where(blocked[i] & ~blocked[i].all(), -np.inf, online[i]))) for i in range(4)
    ]
    expected_y = cfg.gamma * target[np.arange(4), free_best]
    q_taken = learner.q_values(obs)[0, :, 0]
    loss = learner.update(batch)[0]
    assert np.isclose(loss, np.mean((q_taken - expected_y) ** 2), rtol=1e-5)
    assert any(blocked[i, int(np.argmax(online[i]))] for i in range(4))  # the shield changed a pick


def test_dropout_masks_are_the_generators_bytes():
    """The masks are exactly ``rng.bytes`` thresholded (the fast raw-draw path included), so
    a run's dropout stream is fixed by its seed; sizes that are not a multiple of 8 too."""
    for shape in ((32, 64), (5, 3)):
        rngs = [np.random.default_rng([s, 3]) for s in range(3)]
        reference = [np.random.default_rng([s, 3]) for s in range(3)]
        for _ in range(3):
            masks = dropout_masks(rngs, shape, 0.1, 3)
            size = int(np.prod(shape)) * 3
            raw = np.stack(
                [np.frombuffer(r.bytes(size), dtype=np.uint8).reshape(3, *shape) for r in reference], axis=1
            )
            expected = (raw >= 26).astype(np.float32) * np.float32(256 / 230)
            assert all(torch.equal(m, torch.from_numpy(e)) for m, e in zip(masks, expected))


def test_adam_step_matches_optimizer_step_across_keep_and_checkpoint():
    """Dropping runs from the stack and restoring from a checkpoint keep the functional Adam on
    the optimizer's state: the weights equal those of a learner that uses ``optimizer.step()``.
    (No dropout: the trainer's checkpoint, not the learner's state dict, carries the mask generators.)"""
    cfg = AgentConfig.for_algo("ddqna", hidden=8, batch_size=4, dropout=0.0)

    def batches(k, n, seed):
        rng = np.random.default_rng(seed)
        return [
            ReplaySample(
                rng.random((k, 4, 2), dtype=np.float32),
                rng.integers(8, size=(k, 4)),
                rng.normal(size=(k, 4)).astype(np.float32) * 30,
                rng.random((k, 4, 2), dtype=np.float32),
                np.zeros((k, 4), np.float32),
            )
            for _ in range(n)
        ]

    ours, reference = StackedDoubleDQN(2, cfg, [0, 1, 2]), StackedDoubleDQN(2, cfg, [0, 1, 2])
    reference._adam_step = optimizer_step.__get__(reference)
    for batch in batches(3, 5, 0):
        ours.update(batch)
        reference.update(batch)
    ours.keep([0, 2])
    reference.keep([0, 2])
    for batch in batches(2, 5, 1):
        ours.update(batch)
        reference.update(batch)
    restored = StackedDoubleDQN(2, cfg, [0, 2])
    restored.load_state_dict(ours.state_dict())
    for batch in batches(2, 5, 2):
        restored.update(batch)
        reference.update(batch)
    for a, b in zip(restored.params, reference.params):
        assert torch.equal(a, b)
