"""``MazeEnv``: the paper's grid world as a Gymnasium environment (docs/algorithm.md, sections 1-3).

One ``step`` follows docs/algorithm.md, section 1, rule by rule. The move rule lives in ``sim.moves``, the
rewards in ``sim.rewards`` and the observations in ``sim.observations``; this module keeps
the episode's state and the order of the rules. All randomness (obstacle motion) comes from
``self.np_random``. The env does not draw: rendering lives in ``app/``.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from sim.astar import COST_EPS, GuidanceTable
from sim.constants import MOVE_COSTS, N_ACTIONS, Cell
from sim.maze import Maze
from sim.motions import Ground, motion_for
from sim.moves import BLOCKED, CORNER, OBSTACLE, action_mask_table, classify_move, move_target
from sim.observations import local_observation, onehot_observation, padded_walls, position_observation
from sim.options import (
    BLOCKED_MOVES,
    ENV_DEFAULTS,
    LOCAL_WINDOW,
    MAX_LOCAL_WINDOW,
    MAX_STEPS,
    VISIT_CAP,
    EnvOptions,
    check_local_view,
    check_visit_cap,
    local_observation_size,
    observation_size,
)
from sim.rewards import RewardConfig, final_terms, step_terms

__all__ = [
    "BLOCKED_MOVES",
    "ENV_DEFAULTS",
    "EnvOptions",
    "LOCAL_WINDOW",
    "MAX_LOCAL_WINDOW",
    "MAX_STEPS",
    "REASONS",
    "VISIT_CAP",
    "MazeEnv",
    "RewardConfig",
    "check_local_view",
    "check_visit_cap",
    "guidance_for",
    "local_observation_size",
    "observation_size",
    "register_env",
    "visited_pct",
]

REASONS = ("goal", "wall", "corner", "dynamic", "max_steps")
_MAZE_CACHE: dict[tuple[bytes, tuple[int, int], Cell], tuple[GuidanceTable, np.ndarray]] = {}


def visited_pct(visited: int, maze: Maze) -> float:
    """Distinct cells visited as a percentage of all the maze's cells (walls included)."""
    return 100.0 * visited / (maze.rows * maze.cols)


def _static_tables(maze: Maze) -> tuple[GuidanceTable, np.ndarray]:
    """The maze's guidance table and action-mask table, built once per (walls, goal) and cached."""
    key = (np.packbits(maze.walls).tobytes(), maze.shape, maze.goal)
    tables = _MAZE_CACHE.get(key)
    if tables is None:
        if len(_MAZE_CACHE) > 4096:
            _MAZE_CACHE.clear()
        tables = _MAZE_CACHE[key] = (GuidanceTable(maze.walls, maze.goal), action_mask_table(maze.walls))
    return tables


def guidance_for(maze: Maze) -> GuidanceTable:
    """The maze's guidance table (A* next action from every cell), cached per (walls, goal)."""
    return _static_tables(maze)[0]


class MazeEnv(gym.Env):
    """A maze with a start, a goal, static walls and moving obstacles; 8 actions with the corner rule."""

    metadata = {"render_modes": []}

    def __init__(
        self,
        maze: Maze,
        *,
        options: EnvOptions = ENV_DEFAULTS,
        **settings: Any,
    ):
        """``options`` (``EnvOptions``), with any of its fields given as ``settings`` on top."""
        #: what this env was built with (checked by ``EnvOptions``)
        self.options = options = options.with_(**settings)
        obs = options.obs
        self.local_view = options.local_view
        self.obstacle_reach = options.obstacle_reach
        self.mask_obstacles = options.mask_obstacles
        self.mask_patience = options.mask_patience
        self.mask_risk = options.mask_risk
        self.mask_corner_stay = options.mask_corner_stay
        self.visit_cap = options.visit_cap
        self.reward_mode = options.reward
        self.obs_mode = obs
        self.max_steps = options.max_steps
        self.blocked_move = options.blocked_move
        self.rewards = options.reward_config
        self.action_space = gym.spaces.Discrete(N_ACTIONS)
        if obs == "position":
            self.observation_space = gym.spaces.Box(0.0, 1.0, shape=(2,), dtype=np.float32)
        elif obs == "onehot":
            self.observation_space = gym.spaces.Box(
                0.0, 1.0, shape=(maze.rows * maze.cols,), dtype=np.float32
            )
        else:
            self.observation_space = gym.spaces.Box(
                -1.0, 1.0, shape=(local_observation_size(self.local_view),), dtype=np.float32
            )
        self.set_maze(maze)
        # The episode state exists before the first reset (a view may draw a fresh env).
        self._start_episode()
        self.done = True

    # ------------------------------------------------------------------ maze
    def set_maze(self, maze: Maze) -> None:
        """Switch to another maze (takes effect at the next ``reset``); the observation space is kept."""
        self.maze = maze
        self.rows, self.cols = maze.shape
        self.walls = maze.walls
        self.guidance, self._mask_table = _static_tables(maze)
        self._shortest_table: np.ndarray | None = None  # built when ``reach-shortest`` first needs it
        #: what the obstacles' motions read (walls, goal, the random walk's moves per cell)
        self._ground = Ground(maze.walls, maze.goal)
        self._walls_list = self._ground.walls_list
        #: one motion object per obstacle (``sim.motions``), in ``maze.obstacles`` order
        self.motions = [motion_for(self._ground, o) for o in maze.obstacles]
        self._goal = maze.goal
        self._padded_walls = padded_walls(maze.walls, self.local_view)

    def _start_episode(self) -> None:
        self.agent: Cell = self.maze.start
        self.obstacle_cells: list[Cell] = [o.cell for o in self.maze.obstacles]
        for motion in self.motions:
            motion.reset()
        self.visit_counts: dict[Cell, int] = {self.agent: 1}
        self.steps = 0
        self.done = False
        self.last_reason: str | None = None

    # ------------------------------------------------------------------ API
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """Start an episode: the agent on the start cell, obstacles on their start cells."""
        super().reset(seed=seed)
        if options and "maze" in options:
            self.set_maze(options["maze"])
        self._start_episode()
        info = {
            "reason": None,
            "blocked": False,
            "steps": 0,
            "visited": 1,
            "astar_action": self.guidance.action(self.agent),
            "reward_terms": {},
            "action_mask": self.action_mask(),
        }
        return self._observe(), info

    def step(self, action):
        """Apply one action following docs/algorithm.md, section 1; returns the Gymnasium 5-tuple."""
        action = int(action)
        if not 0 <= action < N_ACTIONS:
            raise ValueError(f"action must be 0..7, got {action}")
        if self.done:
            raise RuntimeError("step() called on a finished episode; call reset() first")
        self.steps += 1
        before = self.agent
        # 1. where the move goes
        outcome = classify_move(self._walls_list, before, action, self.obstacle_cells)
        target = move_target(before, action)
        reason: str | None = None
        blocked = outcome in BLOCKED
        # 2. a blocked move keeps the agent in place, or ends the episode under ``collide``
        if blocked:
            if self.blocked_move == "collide":
                reason = CORNER if outcome == CORNER else "wall"
            target = before
        # 3. into a dynamic obstacle
        elif outcome == OBSTACLE:
            reason = "dynamic"

        if reason is None:
            terms = step_terms(
                self.rewards,
                self.reward_mode,
                before,
                target,
                self._goal,
                self.visit_counts,
                self.obstacle_cells,
            )
            # 4. the agent is on its target (its own cell after a blocked move: one more visit)
            self.agent = target
            self.visit_counts[target] = self.visit_counts.get(target, 0) + 1
            if target == self._goal:
                reason = "goal"
            # 5. obstacles move; one entering the agent's cell is a collision
            elif self._move_obstacles():
                reason = "dynamic"
        if reason is not None:
            terms = final_terms(self.rewards, reason)
        reward = float(sum(terms.values()))
        terminated = reason is not None
        truncated = False
        # 6. step limit
        if not terminated and self.steps >= self.max_steps:
            truncated = True
            reason = "max_steps"
        self.done = terminated or truncated
        self.last_reason = reason
        info = {
            "reason": reason,
            "blocked": blocked,
            "steps": self.steps,
            "visited": len(self.visit_counts),
            "astar_action": self.guidance.action(self.agent),
            "reward_terms": terms,
            "action_mask": self.action_mask(),
        }
        return self._observe(), reward, terminated, truncated, info

    def action_mask(self, cell: Cell | None = None) -> np.ndarray:
        """int8 of length 8: 1 where the static maze allows the move from ``cell`` (default: the
        agent's) — grid edge, walls and the corner rule against walls (Gymnasium's convention).
        With ``mask_obstacles`` also 0 for a move onto an obstacle or into a cell one may enter
        next (:meth:`obstacle_next_cells`), unless that leaves no move at all or the agent has
        been on ``cell`` ``mask_patience`` times this episode (it is pacing: it may take the risk).
        What is left then is ``mask_risk``'s (:meth:`_risk_mask`)."""
        r, c = self.agent if cell is None else cell
        mask = self._mask_table[r, c].copy()  # a fresh array per call (Gymnasium: infos share no data)
        if not (self.mask_obstacles and self.obstacle_cells):
            return mask
        out_of_patience = self.mask_patience and self.visit_counts.get((r, c), 0) >= self.mask_patience
        if not out_of_patience:
            danger = set(self.obstacle_cells).union(self.obstacle_next_cells())
            safe = mask.copy()
            for action in np.flatnonzero(mask):
                if self._mask_outcome((r, c), int(action)) in danger:
                    safe[action] = 0
            if safe.any():
                return safe
        if self.mask_risk == "any":
            return mask
        return self._risk_mask((r, c), mask, bool(out_of_patience))

    def _mask_outcome(self, cell: Cell, action: int) -> Cell:
        """Where the mask takes a statically allowed move from ``cell`` to end: its target, or
        with ``mask_corner_stay`` the agent's own cell when an obstacle blocks the diagonal at
        its corner (the env then keeps the agent in place, and an obstacle may step onto it).
        Every rule of the mask (its danger, ``mask_risk``'s narrowings) asks this."""
        if (
            self.mask_corner_stay
            and classify_move(self._walls_list, cell, action, self.obstacle_cells) == CORNER
        ):
            return cell
        return move_target(cell, action)

    def _risk_mask(self, cell: Cell, mask: np.ndarray, out_of_patience: bool) -> np.ndarray:
        """The static ``mask`` narrowed by ``mask_risk`` once the obstacles' reach is let go of;
        each narrowing is skipped when it would leave no move."""
        risky = mask.copy()
        outcome = {int(a): self._mask_outcome(cell, int(a)) for a in np.flatnonzero(mask)}
        for action, lands in outcome.items():
            # onto an obstacle's own cell the env ends the episode before it moves: never a gamble
            if lands in self.obstacle_cells:
                risky[action] = 0
        if not risky.any():
            return mask
        if not out_of_patience or self.mask_risk == "reach":
            return risky
        if self.mask_risk == "reach-shortest":
            # the blind planner's moves: every such step is nearer the goal, so no loop can be
            # made of cells the agent is out of patience on (a move that stays is no such step)
            narrowed = risky & self._shortest_moves()[cell]
            narrowed[[a for a, lands in outcome.items() if lands == cell]] = 0
        else:  # reach-fresh: the least-visited cells left, so a loop wears itself out
            counts = {a: self.visit_counts.get(outcome[int(a)], 0) for a in np.flatnonzero(risky)}
            fewest = min(counts.values())
            narrowed = np.zeros_like(risky)
            narrowed[[a for a, n in counts.items() if n == fewest]] = 1
        return narrowed if narrowed.any() else risky

    def _shortest_moves(self) -> np.ndarray:
        """``(rows, cols, 8)`` int8: 1 for a static move along a shortest path to the goal (its
        step plus the target's cost-to-goal is the cell's, by the guidance table's costs)."""
        if self._shortest_table is None:
            costs = self.guidance.costs
            table = np.zeros_like(self._mask_table)
            for r, c, action in zip(*np.nonzero(self._mask_table)):
                tr, tc = move_target((int(r), int(c)), int(action))
                step = MOVE_COSTS[action]
                if np.isfinite(costs[r, c]) and abs(step + costs[tr, tc] - costs[r, c]) < COST_EPS:
                    table[r, c, action] = 1
            self._shortest_table = table
        return self._shortest_table

    # ------------------------------------------------------------------ obstacles
    def _move_obstacles(self) -> bool:
        """Move every obstacle by its model; True when one enters the agent's cell."""
        hit = False
        cells = self.obstacle_cells  # moved in place: a later obstacle sees the earlier ones' moves
        for i, motion in enumerate(self.motions):
            cell = cells[i] = motion.step(cells[i], self.np_random, cells)
            if cell == self.agent:
                hit = True
        return hit

    def random_walk_moves(self, cell: Cell) -> list[Cell]:
        """The neighbours a random-walk obstacle on ``cell`` may enter by the static rules
        (the move rule against walls, and never the goal), in action order."""
        return list(self._ground.walk_moves(cell))

    # ------------------------------------------------------------------ observation
    def _observe(self) -> np.ndarray:
        return self.observation_at(self.agent)

    def observation_at(self, cell: Cell) -> np.ndarray:
        """The observation the agent would get on ``cell`` now (obstacles and visits as they
        are): the env's own observation when ``cell`` is the agent's, the Q map's elsewhere."""
        if self.obs_mode == "position":
            return position_observation(cell, (self.rows, self.cols))
        if self.obs_mode == "onehot":
            return onehot_observation(cell, (self.rows, self.cols))
        return local_observation(
            cell,
            self._goal,
            (self.rows, self.cols),
            self._padded_walls,
            self.local_view,
            self.obstacle_cells,
            self.visit_counts,
            self.obstacle_next_cells() if self.obstacle_reach else (),
            self.visit_cap,
        )

    def obstacle_next_cells(self) -> list[Cell]:
        """The cells the obstacles may enter on their next move, each motion's ``next_cells``
        (a random walk's allowed neighbours, a patrol's next cell on its route)."""
        out: list[Cell] = []
        for motion, cell in zip(self.motions, self.obstacle_cells):
            out.extend(motion.next_cells(cell))
        return out

    # ------------------------------------------------------------------ checkpoints
    def get_state(self) -> dict[str, Any]:
        """The episode's mutable state as plain data (agent, obstacles, visits, counters, rng)."""
        return {
            "agent": list(self.agent),
            "obstacle_cells": [list(c) for c in self.obstacle_cells],
            # every motion's phase under the names of the first motion that had one
            "patrol_index": [m.index for m in self.motions],
            "patrol_dir": [m.direction for m in self.motions],
            "visit_counts": [[r, c, n] for (r, c), n in self.visit_counts.items()],
            "steps": self.steps,
            "done": self.done,
            "rng": self.np_random.bit_generator.state,
        }

    def set_state(self, state: dict[str, Any]) -> None:
        """Restore ``get_state`` output (the caller validates it against the maze first)."""
        self.agent = (int(state["agent"][0]), int(state["agent"][1]))
        self.obstacle_cells = [(int(r), int(c)) for r, c in state["obstacle_cells"]]
        for motion, index, direction in zip(self.motions, state["patrol_index"], state["patrol_dir"]):
            motion.index, motion.direction = int(index), int(direction)
        self.visit_counts = {(int(r), int(c)): int(n) for r, c, n in state["visit_counts"]}
        self.steps = int(state["steps"])
        self.done = bool(state["done"])
        self.np_random.bit_generator.state = state["rng"]


def register_env() -> None:
    """Register ``DDQNAMaze-v0`` with Gymnasium (idempotent)."""
    if "DDQNAMaze-v0" not in gym.registry:
        gym.register(id="DDQNAMaze-v0", entry_point="sim.env:MazeEnv")


register_env()
