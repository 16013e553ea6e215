"""The one training loop: ``Trainer.step()`` advances K runs by one env step each.

Each run has its own maze, seed, network slice, replay ring, epsilon and episode counter.
A step (docs/algorithm.md, section 4; paper Eq. 5) for every active run:

1. choose the action: with probability epsilon a random one (``random``); otherwise, with
   probability ``guidance_p``, the A* action from the guidance table (``astar``); otherwise
   ``argmax Q`` (``network``; over the moves the maze allows for a masked run) — one stacked
   forward serves every run that needs it;
2. step the run's env and store the transition;
3. one stacked Double DQN update (at most one gradient step per run);
4. at an episode's end: record its metrics row, decay epsilon, reset the env; a run that has
   done all its episodes leaves the stack and stops costing work.

K = 1 (the GUI, ``train``) is the same code path as K = 8 (the experiment runner).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import torch

from agents.baselines.planners import AStarReplanPolicy
from agents.errors import AgentError
from agents.learning.algorithms import is_dqn, listed
from agents.learning.carry import Carry
from agents.learning.config import AgentConfig
from agents.learning.ddqn import StackedDoubleDQN, check_stackable
from agents.learning.network import q_forward
from agents.learning.policy import QPolicy
from agents.learning.replay import StackedReplayBuffer
from sim.constants import N_ACTIONS, Cell
from sim.env import MazeEnv
from sim.maze import Maze
from sim.moves import masked_argmax
from sim.observations import MAX_ONEHOT_CELLS

SOURCES = ("random", "astar", "network")
#: ``astar-replan`` keeps nothing between steps, so one instance serves every run
_REPLAN = AStarReplanPolicy()


def guided_action(env: MazeEnv, planner: str) -> int | None:
    """The guided move from the agent's cell (``AgentConfig.guidance_planner``): the static A*
    table's ('static'; None at the goal or where no path exists) or ``astar-replan``'s ('replan')."""
    if planner == "replan":
        return _REPLAN.act(None, env)
    return env.guidance.action(env.agent)


@dataclass
class StepResult:
    """What one run did in one ``Trainer.step()``."""

    run: int
    """Index of the run in the trainer (stable; not the stack slot)."""
    episode: int
    """0-based index of the episode this step belongs to."""
    step: int
    """Steps taken in this episode so far, this one included."""
    cell_before: Cell
    action: int
    source: str
    """Where the action came from: 'random', 'astar' or 'network'."""
    reward: float
    reward_terms: dict[str, float]
    reason: str | None
    """End reason when the episode ended with this step (goal, wall, corner, dynamic, max_steps)."""
    blocked: bool
    """The move was blocked (edge, wall, corner rule): under ``stay`` the agent did not move."""
    episode_done: bool
    cell_after: Cell
    epsilon: float
    loss: float | None
    """This run's loss of the gradient step taken with this env step, if any."""
    astar_action: int | None
    record: dict[str, Any] | None = None
    """The metrics.csv row of the finished episode, when ``episode_done``."""
    run_finished: bool = False
    """True when this was the run's last episode."""


@dataclass
class RunState:
    """Book-keeping of one run inside the trainer."""

    maze: Maze
    config: AgentConfig
    seed: int
    env: MazeEnv
    rng: np.random.Generator
    replay_rng: np.random.Generator
    guidance_p: float
    epsilon: float
    obs: np.ndarray
    episode: int = 0
    finished: bool = False
    history: list[dict[str, Any]] = field(default_factory=list)
    path: list[Cell] = field(default_factory=list)
    ep_reward: float = 0.0
    ep_losses: list[float] = field(default_factory=list)
    ep_sources: dict[str, int] = field(default_factory=lambda: {s: 0 for s in SOURCES})
    ep_started: float = 0.0
    env_steps: int = 0
    updates: int = 0
    final_weights: dict[str, torch.Tensor] | None = None
    family: list[Maze] | None = None
    """Multi-maze training: every episode draws its maze from here (``local`` observations)."""
    family_rng: np.random.Generator | None = None
    maze_index: int = 0
    """Index of the current maze in ``family``."""
    started_from: str | None = None
    """The run this one started from (the sequential protocol), or None (a fresh start)."""
    carry: Carry | None = None
    """What this run handed on when it finished (kept with ``keep_carries``)."""


def make_env(maze: Maze, config: AgentConfig) -> MazeEnv:
    """The env a config trains and tests on."""
    return MazeEnv(maze, options=config.env())


class Trainer:
    """K Double-DQN-family runs stepped in lockstep with one stacked forward and update."""

    def __init__(
        self,
        mazes: list[Maze],
        configs: list[AgentConfig],
        seeds: list[int],
        families: list[list[Maze] | None] | None = None,
        starts: list[Carry | None] | None = None,
        keep_carries: bool = False,
    ):
        """``families[k]``, when given, makes run k draw a maze from it every episode (its
        ``mazes[k]`` is then only the first episode's maze). ``starts[k]``, when given, starts
        run k from what a previous run handed on (the sequential protocol, ``agents.learning.carry``);
        with ``keep_carries`` each run's own carry is kept when it finishes (``RunState.carry``)."""
        families = families or [None] * len(mazes)
        if not (len(mazes) == len(configs) == len(seeds) == len(families)) or not mazes:
            raise AgentError("a trainer needs as many mazes, configs and seeds, and at least one run")
        for cfg in configs:
            if not is_dqn(cfg.algo):
                raise AgentError(f"the DQN trainer runs {listed('dqn')}, not {cfg.algo!r}")
        check_stackable(configs)
        self.config = configs[0]
        self.runs: list[RunState] = []
        for maze, cfg, seed, family in zip(mazes, configs, seeds, families):
            if family is not None and cfg.obs != "local":
                raise AgentError(
                    f"training on a maze family needs obs 'local': {cfg.obs} observations tie a policy to one maze"
                )
            if cfg.obs == "onehot" and maze.rows * maze.cols > MAX_ONEHOT_CELLS:
                raise AgentError(
                    f"obs 'onehot' takes mazes of at most {MAX_ONEHOT_CELLS} cells; this one has {maze.rows * maze.cols}"
                )
            env = make_env(maze, cfg)
            obs, _ = env.reset(seed=int(seed))
            self.runs.append(
                RunState(
                    maze=maze,
                    config=cfg,
                    seed=int(seed),
                    env=env,
                    rng=np.random.default_rng([int(seed), 1]),
                    replay_rng=np.random.default_rng([int(seed), 2]),
                    guidance_p=cfg.guidance_p,
                    epsilon=cfg.epsilon_start,
                    obs=obs,
                    path=[env.agent],
                    ep_started=time.perf_counter(),
                    family=family,
                    family_rng=np.random.default_rng([int(seed), 4]) if family else None,
                )
            )
        obs_dim = int(self.runs[0].obs.shape[0])
        self.obs_dim = obs_dim
        self.learner = StackedDoubleDQN(obs_dim, self.config, [r.seed for r in self.runs])
        self.replay = StackedReplayBuffer(len(self.runs), self.config.replay_size, obs_dim)
        self.keep_carries = keep_carries
        for k, carry in enumerate(starts or []):
            if carry is not None:
                self._start_from(k, carry)
        self.learner.settle_steps()
        #: stack slot -> run index, for the runs still training
        self.active: list[int] = list(range(len(self.runs)))
        self.total_steps = 0

    def _start_from(self, k: int, carry: Carry) -> None:
        """Run ``k`` starts from ``carry``: its weights, and its target, Adam state and replay
        as the run's ``carry_*`` settings say; epsilon and p start afresh (paper Section 4.1)."""
        cfg = self.runs[k].config
        self.learner.set_run_state(k, carry.network, target=cfg.carry_target, optimizer=cfg.carry_optimizer)
        if cfg.carry_replay and carry.replay is not None:
            if carry.replay["records"].shape[1] != self.replay.records.shape[2]:
                raise AgentError(
                    f"{carry.source}: its replay memory holds other observations than this run's (obs or maze size)"
                )
            memory = dict(carry.replay)
            if memory["size"] > self.replay.capacity:  # a smaller ring: keep the newest transitions
                order = np.roll(memory["records"], -int(memory["position"]), axis=0)
                memory = {
                    "records": order[-self.replay.capacity :],
                    "position": 0,
                    "size": self.replay.capacity,
                }
            self.replay.set_run_memory(k, memory)
        self.runs[k].started_from = carry.source

    def carry(self, run: int) -> Carry:
        """What run ``run`` hands on now (or handed on when it finished, with ``keep_carries``)."""
        state = self.runs[run]
        if state.carry is not None:
            return state.carry
        if run not in self.active:
            raise AgentError("a finished run's carry is kept only by a trainer made with keep_carries")
        slot = self.active.index(run)
        return Carry(source="", network=self.learner.run_state(slot), replay=self.replay.run_memory(slot))

    @classmethod
    def single(cls, maze: Maze, config: AgentConfig, seed: int) -> "Trainer":
        """A trainer with one run (the GUI's and the ``train`` command's case)."""
        return cls([maze], [config], [seed])

    @property
    def finished(self) -> bool:
        """True when every run has done all its episodes."""
        return not self.active

    def set_guidance_p(self, run: int, p: float) -> None:
        """Change a run's A* probability; it applies from the next step."""
        if not 0.0 <= p <= 1.0:
            raise AgentError(f"guidance p must be in [0, 1], got {p}")
        self.runs[run].guidance_p = float(p)

    def extend(self, run: int, episodes: int) -> None:
        """Give run ``run`` ``episodes`` more episodes; a finished run of a one-run trainer trains on
        (its network and replay slices are still in the stack: only runs of a larger stack leave it)."""
        state = self.runs[run]
        if episodes < 1:
            raise AgentError(f"extend by at least one episode, got {episodes}")
        if state.finished and len(self.runs) != 1:
            raise AgentError("only a one-run trainer can train on after its run finished")
        state.config = state.config.replace(episodes=state.config.episodes + int(episodes))
        if state.finished:
            state.finished, state.final_weights, state.carry = False, None, None
            self.active = [run]
            if state.family:  # the draw the episode's end skipped because the run was done
                state.maze_index = int(state.family_rng.integers(len(state.family)))
                state.maze = state.family[state.maze_index]
                state.obs, _ = state.env.reset(options={"maze": state.maze})
            else:
                state.obs, _ = state.env.reset()
            state.path = [state.env.agent]
            state.ep_started = time.perf_counter()

    def q_values(self, run: int, obs: np.ndarray) -> np.ndarray:
        """Run ``run``'s Q values (dropout off) for a batch of observations ``(B, obs_dim)``."""
        if run in self.active:
            slot = self.active.index(run)
            with torch.no_grad():
                params = [p[slot : slot + 1] for p in self.learner.params]
                return q_forward(params, torch.from_numpy(np.asarray(obs, np.float32))[None])[0].numpy()
        return QPolicy(self.weights(run)).q_values(obs)

    def weights(self, run: int) -> dict[str, torch.Tensor]:
        """The run's current (or final) online network as a tensor dict."""
        state = self.runs[run]
        if state.final_weights is not None:
            return state.final_weights
        return self.learner.run_weights(self.active.index(run))

    # ------------------------------------------------------------------ the loop
    def _choose(self, state: RunState) -> tuple[int | None, str]:
        """Paper Eq. 5: random with prob. eps, else A* with prob. p, else the network (None here)."""
        if state.rng.random() < state.epsilon:
            return int(state.rng.integers(N_ACTIONS)), "random"
        if state.guidance_p > 0.0 and state.rng.random() < state.guidance_p:
            action = guided_action(state.env, state.config.guidance_planner)
            if action is not None:
                return action, "astar"
        return None, "network"

    def step(self) -> list[StepResult]:
        """One env step for every active run and at most one gradient update per run."""
        if not self.active:
            return []
        runs = [self.runs[i] for i in self.active]
        choices = [self._choose(state) for state in runs]
        obs = np.stack([state.obs for state in runs])
        if any(action is None for action, _ in choices):
            q = self.learner.q_values(obs[:, None, :])[:, 0, :]
            masks = np.stack([state.env.action_mask() for state in runs]) if self.config.action_mask else None
            greedy = masked_argmax(q, masks).tolist()
            choices = [(greedy[slot] if a is None else a, src) for slot, (a, src) in enumerate(choices)]

        n = len(runs)
        actions = np.empty(n, dtype=np.int64)
        rewards = np.empty(n, dtype=np.float32)
        terminated = np.zeros(n, dtype=np.float32)
        next_obs = np.empty_like(obs)
        next_masks = np.empty((n, N_ACTIONS), dtype=np.int8) if self.config.action_mask else None
        outcomes = []
        for slot, (state, (action, source)) in enumerate(zip(runs, choices)):
            cell_before = state.env.agent
            ob, reward, term, trunc, info = state.env.step(action)
            actions[slot], rewards[slot], terminated[slot], next_obs[slot] = action, reward, float(term), ob
            if next_masks is not None:
                next_masks[slot] = info["action_mask"]
            outcomes.append((cell_before, action, source, reward, term, trunc, info))
        self.replay.add(obs, actions, rewards, next_obs, terminated, next_masks)

        losses = None
        if self.replay.size >= max(self.config.learning_starts, 1):
            batch = self.replay.sample([state.replay_rng for state in runs], self.config.batch_size)
            losses = self.learner.update(batch).tolist()
        self.total_steps += 1

        results = []
        finished_slots = []
        for slot, (state, (cell_before, action, source, reward, term, trunc, info)) in enumerate(
            zip(runs, outcomes)
        ):
            run_index = self.active[slot]
            state.env_steps += 1
            state.ep_reward += reward
            state.ep_sources[source] += 1
            loss = None
            if losses is not None:
                loss = losses[slot]
                state.ep_losses.append(loss)
                state.updates += 1
            state.path.append(state.env.agent)
            done = term or trunc
            result = StepResult(
                run=run_index,
                episode=state.episode,
                step=info["steps"],
                cell_before=cell_before,
                action=action,
                source=source,
                reward=reward,
                reward_terms=info["reward_terms"],
                reason=info["reason"],
                blocked=info["blocked"],
                episode_done=done,
                cell_after=state.env.agent,
                epsilon=state.epsilon,
                loss=loss,
                astar_action=info["astar_action"],
            )
            if done:
                result.record = self._end_episode(state, info)
                if state.finished:
                    result.run_finished = True
                    state.final_weights = self.learner.run_weights(slot)
                    if self.keep_carries:  # before the run leaves the stack
                        state.carry = self.carry(run_index)
                    finished_slots.append(slot)
            else:
                state.obs = next_obs[slot]
            results.append(result)
        if finished_slots:
            keep = [slot for slot in range(n) if slot not in finished_slots]
            self.active = [self.active[slot] for slot in keep]
            if keep:
                self.learner.keep(keep)
                self.replay.keep(keep)
        return results

    def _end_episode(self, state: RunState, info: dict[str, Any]) -> dict[str, Any]:
        """Record the finished episode, decay epsilon (paper Eq. 3), reset the env."""
        now = time.perf_counter()
        steps = info["steps"]
        record = {
            "episode": state.episode,
            **({"maze": state.maze.name} if state.family else {}),
            "steps": steps,
            "reward": state.ep_reward,
            "reason": info["reason"],
            "visited_pct": 100.0 * info["visited"] / (state.maze.rows * state.maze.cols),
            "epsilon": state.epsilon,
            "loss_mean": float(np.mean(state.ep_losses)) if state.ep_losses else None,
            "astar_share": state.ep_sources["astar"] / steps,
            "seconds": now - state.ep_started,
        }
        state.history.append(record)
        state.episode += 1
        state.epsilon = max(state.config.epsilon_end, state.epsilon * state.config.epsilon_decay)
        state.guidance_p *= state.config.guidance_decay
        state.ep_reward, state.ep_losses = 0.0, []
        state.ep_sources = {s: 0 for s in SOURCES}
        state.ep_started = now
        if state.episode >= state.config.episodes:
            state.finished = True
        else:
            if state.family:
                state.maze_index = int(state.family_rng.integers(len(state.family)))
                state.maze = state.family[state.maze_index]
                state.obs, _ = state.env.reset(options={"maze": state.maze})
            else:
                state.obs, _ = state.env.reset()
            state.path = [state.env.agent]
        return record

    def run_to_end(self, on_episode=None) -> None:
        """Step until every run is finished; ``on_episode(result)`` after each episode."""
        while self.active:
            for result in self.step():
                if result.episode_done and on_episode is not None:
                    on_episode(result)
