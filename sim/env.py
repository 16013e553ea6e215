"""``MazeEnv``: the paper's grid world as a Gymnasium environment (DESIGN sections 3-5).

One ``step`` follows DESIGN section 3 rule by rule; the shaped reward is DESIGN section 4
(paper Eq. 1). All randomness (obstacle motion) comes from ``self.np_random``. The env does
not draw: rendering lives in ``app/``.
"""
from __future__ import annotations

import functools
import math
from dataclasses import asdict, dataclass
from typing import Any

import gymnasium as gym
import numpy as np

from sim.astar import GuidanceTable
from sim.constants import DELTAS, N_ACTIONS, Cell
from sim.maze import Maze, patrol_route

REASONS = ("goal", "wall", "corner", "dynamic", "max_steps")
#: default side of the local observation's egocentric windows (DESIGN section 5: at least 5x5)
LOCAL_WINDOW = 5
#: the largest window side accepted (a 21x21 window sees all of a 11x11 maze from any cell)
MAX_LOCAL_WINDOW = 21
#: visit counts in the local observation are divided by this and capped at 1
VISIT_CAP = 3


@dataclass(frozen=True)
class RewardConfig:
    """Coefficients of the shaped (paper Eq. 1) and standard rewards."""

    collision: float = -100.0
    """Whole reward of a step that ends in a wall, corner or dynamic collision."""
    goal: float = 100.0
    """Whole reward of the step that reaches the goal."""
    move: float = -5.0
    """Shaped: every move that does not end the episode."""
    closer: float = 10.0
    """Shaped: the move lowers the Euclidean distance to the goal."""
    near_obstacle: float = -20.0
    """Shaped: the move lowers the Euclidean distance to the nearest dynamic obstacle."""
    revisit: float = -20.0
    """Shaped: times n, entering a cell already visited n times this episode."""
    standard_step: float = -1.0
    """Standard: every step that does not end the episode."""
    closer_potential: bool = False
    """Shaped, beyond the paper: the ``closer`` term becomes ``closer`` x the Euclidean
    distance gained (negative when the move goes away): potential-based shaping (Ng, Harada
    and Russell 1999) without the discount, under which a path's closer terms sum, undiscounted,
    to the same total whatever its length, so the step penalty makes the shortest path the best one. The paper's fixed +10
    a closer move pays a staircase of many short closer moves more than a straight diagonal."""


_GUIDANCE_CACHE: dict[tuple[bytes, tuple[int, int], Cell], GuidanceTable] = {}


def guidance_for(maze: Maze) -> GuidanceTable:
    """The maze's guidance table, built once per (walls, goal) and cached."""
    key = (np.packbits(maze.walls).tobytes(), maze.shape, maze.goal)
    table = _GUIDANCE_CACHE.get(key)
    if table is None:
        if len(_GUIDANCE_CACHE) > 4096:
            _GUIDANCE_CACHE.clear()
        table = _GUIDANCE_CACHE[key] = GuidanceTable(maze.walls, maze.goal)
    return table


def local_observation_size(view: int = LOCAL_WINDOW) -> int:
    """Length of the ``local`` observation vector with ``view`` x ``view`` windows."""
    return 3 + 3 * view * view


def check_local_view(view: Any) -> int:
    """``view`` as a window side, or ``ValueError``: an odd integer in [3, MAX_LOCAL_WINDOW]."""
    if not isinstance(view, int) or isinstance(view, bool) or view % 2 == 0 or not 3 <= view <= MAX_LOCAL_WINDOW:
        raise ValueError(f"local_view must be an odd integer in [3, {MAX_LOCAL_WINDOW}], got {view!r}")
    return view


def blocked_moves(obs: np.ndarray, view: int = LOCAL_WINDOW) -> np.ndarray:
    """Which of the 8 moves a ``local`` observation shows to collide at once: the target cell
    is a wall, outside the grid or an obstacle, or a diagonal breaks the corner rule.

    ``obs`` is ``(..., local_observation_size(view))``; the result is a ``(..., 8)`` bool
    array. It reads only what the agent sees (the shielded agent's action mask, issue 8). A
    diagonal the corner rule blocks is flagged under ``corner_rule: stay`` too (there it would
    leave the agent in place): the shield never takes it.
    """
    n = view * view
    occupied = (obs[..., 3:3 + n] > 0.5) | (obs[..., 3 + n:3 + 2 * n] > 0.5)
    return occupied[..., _move_cells(view)].any(-1)


@functools.lru_cache(maxsize=None)
def _move_cells(view: int) -> np.ndarray:
    """``(8, 3)`` window indices a move needs free: its target and, for a diagonal, both
    orthogonal cells (an orthogonal move repeats its target). Cached: one table per view."""
    half = view // 2
    cells = []
    for dr, dc in DELTAS:
        target = (half + dr) * view + half + dc
        if dr and dc:
            cells.append((target, (half + dr) * view + half, half * view + half + dc))
        else:
            cells.append((target, target, target))
    table = np.array(cells)
    table.flags.writeable = False  # shared by every caller
    return table


class MazeEnv(gym.Env):
    """A maze with a start, a goal, static walls and moving obstacles; 8 actions with the corner rule."""

    metadata = {"render_modes": []}

    def __init__(
        self,
        maze: Maze,
        *,
        reward: str = "shaped",
        obs: str = "position",
        max_steps: int = 1000,
        corner_rule: str = "collide",
        reward_config: RewardConfig | None = None,
        local_view: int = LOCAL_WINDOW,
    ):
        if reward not in ("shaped", "standard"):
            raise ValueError(f"reward must be 'shaped' or 'standard', got {reward!r}")
        if obs not in ("position", "local"):
            raise ValueError(f"obs must be 'position' or 'local', got {obs!r}")
        if corner_rule not in ("collide", "stay"):
            raise ValueError(f"corner_rule must be 'collide' or 'stay', got {corner_rule!r}")
        if not isinstance(max_steps, int) or max_steps < 1:
            raise ValueError(f"max_steps must be a positive integer, got {max_steps!r}")
        self.local_view = check_local_view(local_view)
        self.reward_mode = reward
        self.obs_mode = obs
        self.max_steps = max_steps
        self.corner_rule = corner_rule
        self.rewards = reward_config or RewardConfig()
        self.action_space = gym.spaces.Discrete(N_ACTIONS)
        if obs == "position":
            self.observation_space = gym.spaces.Box(0.0, 1.0, shape=(2,), dtype=np.float32)
        else:
            self.observation_space = gym.spaces.Box(-1.0, 1.0, shape=(local_observation_size(self.local_view),), dtype=np.float32)
        self.set_maze(maze)
        # The episode state exists before the first reset (a view may draw a fresh env).
        self.agent: Cell = self.maze.start
        self.obstacle_cells: list[Cell] = [o.cell for o in self.maze.obstacles]
        self._patrol_index = [0] * len(self.obstacle_cells)
        self._patrol_dir = [1] * len(self.obstacle_cells)
        self.visit_counts: dict[Cell, int] = {self.agent: 1}
        self.last_reason: str | None = None
        self.steps = 0
        self.done = True

    # ------------------------------------------------------------------ maze
    def set_maze(self, maze: Maze) -> None:
        """Switch to another maze (takes effect at the next ``reset``); the observation space is kept."""
        self.maze = maze
        self.rows, self.cols = maze.shape
        self.walls = maze.walls
        self._walls_list = maze.walls.tolist()
        self.guidance = guidance_for(maze)
        self._patrols = [patrol_route(maze.walls, o) if o.motion == "patrol" else None for o in maze.obstacles]
        self._goal = maze.goal
        #: cell -> the random-walk moves the static rules allow from it, filled as cells are reached
        self._walk_moves: dict[Cell, list[Cell]] = {}
        # Padded wall grid so a window is one slice (outside the grid counts as wall).
        pad = self.local_view // 2
        self._padded_walls = np.pad(maze.walls, pad, constant_values=True).astype(np.float32)
        self._scale = (max(self.rows - 1, 1), max(self.cols - 1, 1))
        self._diag = math.hypot(self.rows - 1, self.cols - 1)

    # ------------------------------------------------------------------ API
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """Start an episode: the agent on the start cell, obstacles on their start cells."""
        super().reset(seed=seed)
        if options and "maze" in options:
            self.set_maze(options["maze"])
        self.agent = self.maze.start
        self.obstacle_cells = [o.cell for o in self.maze.obstacles]
        self._patrol_index = [0] * len(self.obstacle_cells)
        self._patrol_dir = [1] * len(self.obstacle_cells)
        self.visit_counts = {self.agent: 1}
        self.steps = 0
        self.done = False
        self.last_reason = None
        info = {
            "reason": None,
            "steps": 0,
            "visited": 1,
            "astar_action": self.guidance.action(self.agent),
            "reward_terms": {},
        }
        return self._observe(), info

    def step(self, action):
        """Apply one action following DESIGN section 3; returns the Gymnasium 5-tuple."""
        action = int(action)
        if not 0 <= action < N_ACTIONS:
            raise ValueError(f"action must be 0..7, got {action}")
        if self.done:
            raise RuntimeError("step() called on a finished episode; call reset() first")
        r, c = self.agent
        dr, dc = DELTAS[action]
        tr, tc = r + dr, c + dc
        self.steps += 1
        reason: str | None = None
        stay = False
        walls = self._walls_list
        obstacles = self.obstacle_cells
        # 2. outside the grid or into a wall
        if not (0 <= tr < self.rows and 0 <= tc < self.cols) or walls[tr][tc]:
            reason = "wall"
        # 3. corner rule: both orthogonal cells of a diagonal must be free of walls and obstacles
        elif dr and dc and (walls[tr][c] or walls[r][tc] or (tr, c) in obstacles or (r, tc) in obstacles):
            if self.corner_rule == "collide":
                reason = "corner"
            else:
                stay = True
        # 4. into a dynamic obstacle
        elif (tr, tc) in obstacles:
            reason = "dynamic"

        terms: dict[str, float] = {}
        if reason is None:
            target = self.agent if stay else (tr, tc)
            if self.reward_mode == "shaped":
                terms = self._shaped_terms(target, stay)
            else:
                terms = {"step": self.rewards.standard_step}
            # 5. the agent moves
            self.agent = target
            if not stay:
                self.visit_counts[target] = self.visit_counts.get(target, 0) + 1
            if target == self._goal:
                reason = "goal"
            else:
                # 6. obstacles move; one entering the agent's cell is a collision
                if self._move_obstacles():
                    reason = "dynamic"

        if reason == "goal":
            terms = {"goal": self.rewards.goal}
        elif reason is not None:
            terms = {"collision": self.rewards.collision}
        reward = float(sum(terms.values()))
        terminated = reason is not None
        truncated = False
        # 7. step limit
        if not terminated and self.steps >= self.max_steps:
            truncated = True
            reason = "max_steps"
        self.done = terminated or truncated
        self.last_reason = reason
        info = {
            "reason": reason,
            "steps": self.steps,
            "visited": len(self.visit_counts),
            "astar_action": self.guidance.action(self.agent),
            "reward_terms": terms,
        }
        return self._observe(), reward, terminated, truncated, info

    # ------------------------------------------------------------------ reward
    def _shaped_terms(self, target: Cell, stay: bool) -> dict[str, float]:
        """Paper Eq. 1 for a non-terminal move from ``self.agent`` to ``target``."""
        cfg = self.rewards
        terms = {"move": cfg.move}
        if stay:
            return terms
        (r, c), (tr, tc), (gr, gc) = self.agent, target, self._goal
        goal_before, goal_after = math.hypot(r - gr, c - gc), math.hypot(tr - gr, tc - gc)
        if cfg.closer_potential:
            terms["closer"] = cfg.closer * (goal_before - goal_after)
        elif goal_after < goal_before:
            terms["closer"] = cfg.closer
        if self.obstacle_cells:  # obstacles at their positions before they move
            nearest_before = nearest_after = math.inf  # a plain loop: this runs on every training step
            for orow, ocol in self.obstacle_cells:
                nearest_before = min(nearest_before, math.hypot(r - orow, c - ocol))
                nearest_after = min(nearest_after, math.hypot(tr - orow, tc - ocol))
            if nearest_after < nearest_before:
                terms["near_obstacle"] = cfg.near_obstacle
        n = self.visit_counts.get(target, 0)
        if n:
            terms["revisit"] = cfg.revisit * n
        return terms

    # ------------------------------------------------------------------ obstacles
    def _move_obstacles(self) -> bool:
        """Move every obstacle by its model; True when one enters the agent's cell."""
        hit = False
        for i, obstacle in enumerate(self.maze.obstacles):
            cell = self.obstacle_cells[i]
            if obstacle.motion == "random_walk":
                options = self._walk_moves.get(cell)
                if options is None:
                    options = self._walk_moves[cell] = self._static_walk_moves(cell)
                if len(self.obstacle_cells) > 1:  # a neighbour is never the obstacle's own cell
                    options = [o for o in options if o not in self.obstacle_cells]
                if options:
                    cell = options[int(self.np_random.integers(len(options)))]
            elif obstacle.motion == "patrol":
                route = self._patrols[i]
                if route and len(route) > 1:
                    j = self._patrol_index[i] + self._patrol_dir[i]
                    if not 0 <= j < len(route):
                        self._patrol_dir[i] *= -1
                        j = self._patrol_index[i] + self._patrol_dir[i]
                    self._patrol_index[i] = j
                    cell = route[j]
            self.obstacle_cells[i] = cell
            if cell == self.agent:
                hit = True
        return hit

    def _static_walk_moves(self, cell: Cell) -> list[Cell]:
        """The neighbours a random-walk obstacle on ``cell`` may enter by the static rules
        (inside the grid, not a wall, not the goal, corner rule), in action order."""
        walls = self._walls_list
        r, c = cell
        options = []
        for dr, dc in DELTAS:
            nr, nc = r + dr, c + dc
            if not (0 <= nr < self.rows and 0 <= nc < self.cols) or walls[nr][nc] or (nr, nc) == self._goal:
                continue
            if dr and dc and (walls[nr][c] or walls[r][nc]):
                continue
            options.append((nr, nc))
        return options

    # ------------------------------------------------------------------ observation
    def _observe(self) -> np.ndarray:
        r, c = self.agent
        if self.obs_mode == "position":
            return np.array([r / self._scale[0], c / self._scale[1]], dtype=np.float32)
        return self.local_observation()

    def local_observation(self) -> np.ndarray:
        """Goal direction and distance, then ``local_view`` x ``local_view`` (default 5x5)
        egocentric windows of walls, of obstacles and of this episode's visits (count / 3,
        capped at 1: the revisit penalty made observable)."""
        r, c = self.agent
        gr, gc = self._goal
        dist = math.hypot(gr - r, gc - c)
        view = self.local_view
        half = view // 2
        out = np.zeros(local_observation_size(view), dtype=np.float32)
        if dist > 0:
            out[0] = (gr - r) / dist
            out[1] = (gc - c) / dist
        out[2] = min(dist / max(self._diag, 1.0), 1.0)
        n = view * view
        out[3:3 + n] = self._padded_walls[r:r + view, c:c + view].ravel()
        for orow, ocol in self.obstacle_cells:
            wr, wc = orow - r + half, ocol - c + half
            if 0 <= wr < view and 0 <= wc < view:
                out[3 + n + wr * view + wc] = 1.0
        base = 3 + 2 * n
        # Loop over this episode's visited cells (a few dozen), not over the window's cells.
        for (vrow, vcol), count in self.visit_counts.items():
            wr, wc = vrow - r + half, vcol - c + half
            if 0 <= wr < view and 0 <= wc < view:
                out[base + wr * view + wc] = min(count, VISIT_CAP) / VISIT_CAP
        return out

    def reward_config_dict(self) -> dict[str, float]:
        """The reward coefficients as plain data (saved in ``run.yaml``)."""
        return asdict(self.rewards)


def register_env() -> None:
    """Register ``DDQNAMaze-v0`` with Gymnasium (idempotent)."""
    if "DDQNAMaze-v0" not in gym.registry:
        gym.register(id="DDQNAMaze-v0", entry_point="sim.env:MazeEnv")


register_env()
