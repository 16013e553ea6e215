"""Double DQN learners for K runs, updated together (docs/algorithm.md, section 5; paper Eq. 4).

The target, for each run and each sampled transition::

    y = r + gamma * (1 - terminated) * Q_target(s', argmax_a Q_online(s', a))

or, for an algorithm without ``double`` (``agents.learning.algorithms``), DQN's
``max_a Q_target(s', a)`` (Mnih et al. 2015).

Truncation (``max_steps``) is not ``terminated``, so it keeps the bootstrap. A masked run
(``AgentConfig.action_mask``) takes that argmax over the moves the static maze allows from ``s'``. The loss is the
MSE between ``Q_online(s, a)`` and ``y``; each run's loss is its own minibatch mean, and the
K losses are summed before ``backward`` so every run gets exactly the gradient it would get
alone. Adam is element-wise, so one Adam over the stacked tensors is K independent Adams.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import torch
from torch.optim.adam import adam as functional_adam

from agents.errors import AgentError
from agents.learning.algorithms import algorithm
from agents.learning.config import AgentConfig
from agents.learning.network import dropout_masks, init_run_params, layer_sizes, q_forward, stack_params
from agents.learning.replay import ReplaySample

#: Settings that must be equal for runs that share one stacked update.
SHARED_SETTINGS = (
    "hidden",
    "dropout",
    "learning_rate",
    "gamma",
    "batch_size",
    "target_update_every",
    "learning_starts",
    "replay_size",
    "obs",
    "local_view",
    "action_mask",
)


def check_stackable(configs: list[AgentConfig]) -> None:
    """Raise ``AgentError`` unless the configs can share one stacked network update."""
    first = configs[0]
    for cfg in configs[1:]:
        if algorithm(cfg.algo).double != algorithm(first.algo).double:
            raise AgentError(f"runs batched together must share one DQN target: {first.algo} vs {cfg.algo}")
        for name in SHARED_SETTINGS:
            if getattr(cfg, name) != getattr(first, name):
                raise AgentError(
                    f"runs batched together must share {name!r}: {getattr(first, name)!r} vs {getattr(cfg, name)!r}"
                )


class StackedDoubleDQN:
    """Online and target Q networks plus Adam for K runs, as ``(K, ...)`` tensors."""

    def __init__(self, obs_dim: int, config: AgentConfig, seeds: list[int]):
        self.obs_dim = obs_dim
        #: one dropout generator per run, so a run's training does not depend on its stack-mates
        self.dropout_rngs = [np.random.default_rng([int(s), 3]) for s in seeds]
        self.config = config
        #: the Double DQN target (else DQN's), the same for every stacked run (``check_stackable``)
        self.double = algorithm(config.algo).double
        stacked = stack_params([init_run_params(obs_dim, config.hidden, seed) for seed in seeds])
        self.params = [p.requires_grad_() for p in stacked]
        self.target = [p.detach().clone() for p in self.params]
        self.optimizer = self._make_optimizer()
        self.updates = 0
        #: per-run Adam step counts, only while runs with different carried counts share the
        #: stack (``set_run_state``); None: one shared count, the usual case
        self.run_steps: list[torch.Tensor] | None = None

    @property
    def n_runs(self) -> int:
        """Number of runs currently stacked."""
        return int(self.params[0].shape[0])

    @torch.no_grad()
    def q_values(self, obs: np.ndarray) -> np.ndarray:
        """Q values (dropout off) for ``obs`` shaped ``(K, B, obs_dim)`` -> ``(K, B, 8)``."""
        return q_forward(self.params, torch.from_numpy(np.ascontiguousarray(obs, dtype=np.float32))).numpy()

    def update(self, batch: ReplaySample) -> np.ndarray:
        """One (Double) DQN gradient step for every stacked run; returns each run's loss."""
        cfg = self.config
        obs = torch.from_numpy(batch.obs)
        next_obs = torch.from_numpy(batch.next_obs)
        actions = torch.from_numpy(batch.actions).unsqueeze(2)
        rewards = torch.from_numpy(batch.rewards)
        terminated = torch.from_numpy(batch.terminated)
        masks = dropout_masks(self.dropout_rngs, (obs.shape[1], cfg.hidden), cfg.dropout, 3)
        q_taken = q_forward(self.params, obs, masks).gather(2, actions).squeeze(2)
        with torch.no_grad():
            # Double DQN: the online network picks the next move; DQN: the target network does
            q_picker_next = q_forward(self.params if self.double else self.target, next_obs)
            if (
                cfg.action_mask and batch.next_mask is not None
            ):  # the masked agent never picks a blocked move: neither does its target
                blocked = torch.from_numpy(batch.next_mask == 0)
                q_picker_next = q_picker_next.masked_fill(blocked & ~blocked.all(2, keepdim=True), -math.inf)
            best_next = q_picker_next.argmax(2, keepdim=True)
            q_next = q_forward(self.target, next_obs).gather(2, best_next).squeeze(2)  # target rates
            y = rewards + cfg.gamma * (1.0 - terminated) * q_next
        per_run_loss = (q_taken - y).pow(2).mean(1)
        self._adam_step(torch.autograd.grad(per_run_loss.sum(), self.params))
        self.updates += 1
        if self.updates % cfg.target_update_every == 0:
            with torch.no_grad():
                for tgt, src in zip(self.target, self.params):
                    tgt.copy_(src)
        return per_run_loss.detach().numpy()

    def _make_optimizer(self) -> torch.optim.Adam:
        """The fused Adam whose state ``_adam_step`` drives; the options that call assumes are checked."""
        optimizer = torch.optim.Adam(self.params, lr=self.config.learning_rate, fused=True)
        group = optimizer.param_groups[0]
        assumed = {
            "amsgrad": False,
            "maximize": False,
            "capturable": False,
            "differentiable": False,
            "fused": True,
        }
        if any(group.get(key) != value for key, value in assumed.items()) or group.get(
            "decoupled_weight_decay", False
        ):
            raise AgentError("_adam_step assumes a plain fused Adam; update it with the optimizer's options")
        return optimizer

    def _adam_step(self, grads: tuple[torch.Tensor, ...]) -> None:
        """Apply ``grads`` with the fused Adam of ``self.optimizer``, called as torch's
        functional ``adam``: the same arithmetic on the same state as ``optimizer.step()``
        (tested bit for bit), without ``Optimizer.step``'s per-call hooks, profiler records,
        state initialisation checks and ``zero_grad``, which at these network sizes cost
        about a fifth of a whole K = 1 update."""
        state = self.optimizer.state
        if self.run_steps is not None:
            self._adam_step_per_run(grads)
            return
        if any(not state.get(p) for p in self.params):  # first step: let Adam create its state
            for p, g in zip(self.params, grads):
                p.grad = g
            self.optimizer.step()
            for p in self.params:
                p.grad = None
            return
        group = self.optimizer.param_groups[0]
        per_param = [state[p] for p in self.params]
        functional_adam(
            self.params,
            list(grads),
            [s["exp_avg"] for s in per_param],
            [s["exp_avg_sq"] for s in per_param],
            [],
            [s["step"] for s in per_param],
            fused=True,
            amsgrad=False,
            beta1=group["betas"][0],
            beta2=group["betas"][1],
            lr=group["lr"],
            weight_decay=group["weight_decay"],
            eps=group["eps"],
            maximize=False,
        )

    def _adam_step_per_run(self, grads: tuple[torch.Tensor, ...]) -> None:
        """The same fused Adam, called once per run on its slices with its own step count:
        Adam's bias correction depends on the step, so runs that carried different counts from
        their previous mazes cannot share one (Adam is element-wise, so a slice alone is
        updated exactly as inside the stack)."""
        group = self.optimizer.param_groups[0]
        per_param = [self.optimizer.state[p] for p in self.params]
        with torch.no_grad():
            for k, step in enumerate(self.run_steps):
                steps = [step.clone() for _ in self.params]  # Adam counts each param's step once
                functional_adam(
                    [p[k] for p in self.params],
                    [g[k] for g in grads],
                    [s["exp_avg"][k] for s in per_param],
                    [s["exp_avg_sq"][k] for s in per_param],
                    [],
                    steps,
                    fused=True,
                    amsgrad=False,
                    beta1=group["betas"][0],
                    beta2=group["betas"][1],
                    lr=group["lr"],
                    weight_decay=group["weight_decay"],
                    eps=group["eps"],
                    maximize=False,
                )
                step.copy_(steps[0])

    def run_state(self, k: int) -> dict[str, Any]:
        """Run ``k``'s online and target weights and Adam state, as plain tensors (copies)."""
        with torch.no_grad():
            out: dict[str, Any] = {
                "params": [p[k].detach().clone() for p in self.params],
                "target": [t[k].clone() for t in self.target],
                "exp_avg": None,
                "exp_avg_sq": None,
                "adam_step": None,
            }
            states = [self.optimizer.state.get(p) for p in self.params]
            if all(states):
                out["exp_avg"] = [s["exp_avg"][k].clone() for s in states]
                out["exp_avg_sq"] = [s["exp_avg_sq"][k].clone() for s in states]
                step = self.run_steps[k] if self.run_steps is not None else states[0]["step"]
                out["adam_step"] = float(step)
        return out

    def set_run_state(self, k: int, carried: dict[str, Any], *, target: bool, optimizer: bool) -> None:
        """Start run ``k`` from ``carried`` (``run_state`` output of a run with the same network
        shapes): its online weights always, its target and Adam state when asked."""
        shapes = [tuple(p.shape[1:]) for p in self.params]
        if [tuple(t.shape) for t in carried["params"]] != shapes:
            raise AgentError("the carried network does not fit this run's network (hidden, obs or maze size)")
        with torch.no_grad():
            for p, w in zip(self.params, carried["params"]):
                p[k] = w
            for t, w in zip(self.target, carried["target"] if target else carried["params"]):
                t[k] = w
        if not optimizer or carried.get("adam_step") is None:
            if self.run_steps is not None:  # another run carried Adam state already
                self._zero_adam_slot(k)
            return
        self._ensure_adam_state()
        self._ensure_run_steps()
        with torch.no_grad():
            for p, m, v in zip(self.params, carried["exp_avg"], carried["exp_avg_sq"]):
                self.optimizer.state[p]["exp_avg"][k] = m
                self.optimizer.state[p]["exp_avg_sq"][k] = v
        self.run_steps[k].fill_(float(carried["adam_step"]))

    def settle_steps(self) -> None:
        """Back to one shared Adam step count when every run's count is the same (a run alone,
        or runs that carried equal counts): the shared path and checkpoints use it."""
        if self.run_steps is None or any(float(t) != float(self.run_steps[0]) for t in self.run_steps):
            return
        for p in self.params:
            self.optimizer.state[p]["step"] = self.run_steps[0].clone()
        self.run_steps = None

    def _ensure_adam_state(self) -> None:
        """Create Adam's (zero) moments now instead of at the first step."""
        for p in self.params:
            state = self.optimizer.state[p]
            if not state:
                state["step"] = torch.tensor(0.0)
                state["exp_avg"] = torch.zeros_like(p, memory_format=torch.preserve_format)
                state["exp_avg_sq"] = torch.zeros_like(p, memory_format=torch.preserve_format)

    def _ensure_run_steps(self) -> None:
        self._ensure_adam_state()
        if self.run_steps is None:
            shared = float(self.optimizer.state[self.params[0]]["step"])
            self.run_steps = [torch.tensor(shared) for _ in range(self.n_runs)]

    def _zero_adam_slot(self, k: int) -> None:
        with torch.no_grad():
            for p in self.params:
                self.optimizer.state[p]["exp_avg"][k] = 0.0
                self.optimizer.state[p]["exp_avg_sq"][k] = 0.0
        self.run_steps[k].fill_(0.0)

    def keep(self, runs: list[int]) -> None:
        """Keep only the runs at these stack indices (finished runs stop costing work)."""
        index = torch.tensor(runs, dtype=torch.long)
        self.dropout_rngs = [self.dropout_rngs[i] for i in runs]
        if self.run_steps is not None:
            self.run_steps = [self.run_steps[i] for i in runs]
        with torch.no_grad():
            for i, p in enumerate(self.params):
                state = self.optimizer.state.get(p)
                p.data = p.data[index].clone()
                self.target[i] = self.target[i][index].clone()
                if state:
                    for key in ("exp_avg", "exp_avg_sq"):
                        state[key] = state[key][index].clone()

    def run_weights(self, k: int) -> dict[str, torch.Tensor]:
        """Run ``k``'s online network as a plain tensor dict (what ``model.pt`` holds)."""
        out: dict[str, torch.Tensor] = {}
        with torch.no_grad():
            for layer in range(len(self.params) // 2):
                out[f"layers.{layer}.weight"] = self.params[2 * layer][k].detach().clone()
                out[f"layers.{layer}.bias"] = self.params[2 * layer + 1][k].detach().clone()
        return out

    # ------------------------------------------------------------------ checkpoints
    def state_dict(self) -> dict[str, Any]:
        """Weights, target weights and optimizer state (tensors and plain data only); with
        ``run_steps``, each run's own Adam step count (runs carried from different earlier runs)."""
        state: dict[str, Any] = {
            "params": [p.detach().clone() for p in self.params],
            "target": [t.clone() for t in self.target],
            "optimizer": self.optimizer.state_dict(),
            "updates": self.updates,
        }
        if self.run_steps is not None:
            state["run_steps"] = torch.stack([t.clone() for t in self.run_steps])
        return state

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Restore from ``state_dict`` output."""
        with torch.no_grad():
            for p, saved in zip(self.params, state["params"]):
                p.data = saved.clone()
        self.target = [t.clone() for t in state["target"]]
        self.optimizer = self._make_optimizer()
        self.optimizer.load_state_dict(state["optimizer"])
        self.updates = int(state["updates"])
        run_steps = state.get("run_steps")
        self.run_steps = None if run_steps is None else [t.clone() for t in run_steps.unbind()]


def greedy_q_network(weights: dict[str, torch.Tensor]) -> list[torch.Tensor]:
    """Rebuild a K=1 parameter list from a ``model.pt`` tensor dict (raises on a bad shape)."""
    params = []
    layer = 0
    while f"layers.{layer}.weight" in weights:
        w, b = weights[f"layers.{layer}.weight"], weights[f"layers.{layer}.bias"]
        if w.ndim != 2 or b.ndim != 2 or b.shape != (1, w.shape[1]):
            raise AgentError(
                f"model.pt: layer {layer} has shapes {tuple(w.shape)} / {tuple(b.shape)}; the file is damaged"
            )
        params += [w.unsqueeze(0).float(), b.unsqueeze(0).float()]
        layer += 1
    if layer != len(layer_sizes(1, 1)):
        raise AgentError(f"model.pt: expected 4 linear layers, found {layer}")
    for i in range(1, layer):
        if params[2 * i].shape[1] != params[2 * i - 2].shape[2]:
            raise AgentError(f"model.pt: layer {i} does not connect to layer {i - 1}; the file is damaged")
    return params
