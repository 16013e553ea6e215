"""Classical planners as test-only policies: what DDQNA's test results are held against.

- ``astar-static`` follows the static A* guidance table (walls only) and is blind to the
  dynamic obstacles: the reference for "what the maze costs when nothing moves".
- ``astar-replan`` replans every step with :func:`sim.astar.astar` on the walls plus the
  obstacles' current cells and every cell each obstacle could move to next: the reference
  for what is achievable with full knowledge of the obstacles.
- ``dstar-lite`` is D* Lite (Koenig & Likhachev 2002, the optimised version of their
  Figure 4) on the same 8-connected corner-rule grid with the same blocked cells as
  ``astar-replan``; it repairs its previous search instead of planning from scratch.

Why block the next cells too: the env moves the obstacles *after* the agent
(docs/algorithm.md, section 1, step 5), so a cell an obstacle can step into is a collision risk for the agent's
next cell. The goal is never blocked by a next cell (reaching it ends the episode before the
obstacles move), and the agent's own cell is never blocked (it is where the plan starts).
When that conservative plan finds no path, the planners fall back to a safe holding move
(one that stays out of the obstacles' reach, towards the goal), then to a path that avoids
only the obstacles' current cells, then to the static A* action (see ``_fallback``;
``safe_moves=False`` skips the holding move).

All planners are deterministic; they do not use the env's random generator.
"""

from __future__ import annotations

import heapq
import math
from typing import Any, Callable

import numpy as np

from agents.errors import AgentError
from sim.astar import COST_EPS, astar, costs_to_goal, move_allowed, neighbours, octile
from sim.constants import DELTAS, MOVE_COSTS, Cell
from sim.env import MazeEnv
from sim.maze import Maze


class PlannerError(AgentError):
    """An unknown planner name or an unusable planner request."""


# ---------------------------------------------------------------------------- helpers
def obstacle_next_cells(env: MazeEnv) -> set[Cell]:
    """Every cell some dynamic obstacle may enter on the next env step, but the goal.

    The env's own rule (``MazeEnv.obstacle_next_cells``: each motion's ``next_cells`` in
    ``sim.motions``): a random walk's allowed neighbours (other obstacles ignored, which
    only adds cells), a patrol's next cell along its route, none for a fixed obstacle.
    The goal is dropped: reaching it ends the episode before the obstacles move.
    """
    out = set(env.obstacle_next_cells())
    out.discard(env.maze.goal)
    return out


def blocked_grid(env: MazeEnv, *, include_next: bool = True) -> np.ndarray:
    """Walls plus the obstacles' current cells (plus their possible next cells), agent cell free."""
    blocked = env.walls.copy()
    for cell in env.obstacle_cells:
        blocked[cell] = True
    if include_next:
        for cell in obstacle_next_cells(env):
            blocked[cell] = True
    blocked[env.agent] = False
    return blocked


def action_towards(cell: Cell, nxt: Cell) -> int:
    """The action that moves from ``cell`` to the neighbouring cell ``nxt``."""
    return DELTAS.index((nxt[0] - cell[0], nxt[1] - cell[1]))


def _static_action(env: MazeEnv) -> int:
    action = env.guidance.action(env.agent)
    return 0 if action is None else int(action)


def _fallback(env: MazeEnv, safe_moves: bool = True) -> tuple[int, str]:
    """The action when no path avoids the obstacles' current and next cells, and its source.

    1. ``safe-move`` (when ``safe_moves``): among the moves that enter neither an obstacle's
       current nor a possible next cell (and obey the corner rule against both), the one
       with the lowest move cost + cost-to-goal on the walls and current obstacle cells. The
       agent has no "wait" action, so this is how it holds back from an obstacle that guards
       the only passage instead of walking into its reach.
    2. ``current-only``: the first move of an A* path avoiding only the current cells.
    3. ``static``: the static A* action.
    """
    agent, goal = env.agent, env.maze.goal
    current = blocked_grid(env, include_next=False)
    if safe_moves:
        conservative = blocked_grid(env)
        to_goal = costs_to_goal(current, goal)
        best, best_action = math.inf, None
        for action, nxt, cost in neighbours(conservative, agent):
            total = cost + float(to_goal[nxt])
            if total < best - COST_EPS:
                best, best_action = total, action
        if best_action is not None and best < math.inf:
            return best_action, "safe-move"
    path = astar(current, agent, goal)
    if path is not None and len(path) > 1:
        return action_towards(path[0], path[1]), "current-only"
    return _static_action(env), "static"


# ---------------------------------------------------------------------------- policies
class AStarStaticPolicy:
    """Follows the static A* guidance table: shortest on the walls, blind to the obstacles."""

    name = "astar-static"

    def __init__(self, maze: Maze | None = None):
        self.maze = maze

    def reset(self, env: MazeEnv) -> None:
        """Nothing to prepare: the env's guidance table is built once per maze."""

    def act(self, obs: np.ndarray, env: MazeEnv) -> int:
        """The guidance table's action from the agent's cell."""
        return _static_action(env)


class AStarReplanPolicy:
    """Replans with A* every step around the obstacles' current and possible next cells."""

    name = "astar-replan"

    def __init__(self, maze: Maze | None = None, *, safe_moves: bool = True):
        self.maze = maze
        #: take a safe holding move before an unsafe path when no safe path exists
        self.safe_moves = safe_moves
        #: how the last action was chosen: "plan", "safe-move", "current-only" or "static"
        self.last_source: str | None = None

    def reset(self, env: MazeEnv) -> None:
        """Nothing to carry between steps: every step plans from scratch."""
        self.last_source = None

    def act(self, obs: np.ndarray, env: MazeEnv) -> int:
        """First move of the A* path on walls + obstacle cells + their next cells (with fallbacks)."""
        path = astar(blocked_grid(env), env.agent, env.maze.goal)
        if path is not None and len(path) > 1:
            self.last_source = "plan"
            return action_towards(path[0], path[1])
        action, self.last_source = _fallback(env, self.safe_moves)
        return action


_ADJACENCY: dict[tuple[int, int], dict[Cell, tuple]] = {}


def _grid_adjacency(rows: int, cols: int) -> dict[Cell, tuple]:
    """Per cell, its in-grid neighbours as ``(cell, cost, corner_a, corner_b)`` (cached per shape).

    The corners are the two orthogonal cells a diagonal passes (``None`` for orthogonal moves).
    """
    adj = _ADJACENCY.get((rows, cols))
    if adj is None:
        adj = {}
        for r in range(rows):
            for c in range(cols):
                out = []
                for action, (dr, dc) in enumerate(DELTAS):
                    nr, nc = r + dr, c + dc
                    if 0 <= nr < rows and 0 <= nc < cols:
                        corners = ((nr, c), (r, nc)) if dr and dc else (None, None)
                        out.append(((nr, nc), MOVE_COSTS[action], corners[0], corners[1]))
                adj[(r, c)] = tuple(out)
        if len(_ADJACENCY) > 64:
            _ADJACENCY.clear()
        _ADJACENCY[(rows, cols)] = adj
    return adj


class DStarLite:
    """D* Lite (Koenig & Likhachev 2002, optimised version) on an 8-connected corner-rule grid.

    Searches backwards from the goal, so ``g(s)`` is the cost from ``s`` to the goal; edge
    costs are 1 (orthogonal) and sqrt(2) (diagonal), infinite when either end is blocked or a
    diagonal passes a blocked orthogonal cell: the same graph and costs as
    :func:`sim.astar.astar`. :meth:`update` takes a new start and blocked grid, repairs the
    changed edges and recomputes only what changed.
    """

    def __init__(self, blocked: np.ndarray, start: Cell, goal: Cell):
        self.blocked = np.array(blocked, dtype=bool)
        self.rows, self.cols = self.blocked.shape
        self._bl: list[list[bool]] = self.blocked.tolist()
        self._adj = _grid_adjacency(self.rows, self.cols)
        self.goal = (int(goal[0]), int(goal[1]))
        self.start = (int(start[0]), int(start[1]))
        self.last = self.start
        self.km = 0.0
        self.g: dict[Cell, float] = {}
        self.rhs: dict[Cell, float] = {self.goal: 0.0}
        self.heap: list[tuple[float, float, int, Cell]] = []
        self.open: dict[Cell, tuple[float, float, int]] = {}
        self._counter = 0
        #: vertices expanded by compute_shortest_path over this planner's life
        self.expansions = 0
        self._push(self.goal, self._key(self.goal))
        self.compute_shortest_path()

    # -- bookkeeping
    def _g(self, s: Cell) -> float:
        return self.g.get(s, math.inf)

    def _rhs(self, s: Cell) -> float:
        return self.rhs.get(s, math.inf)

    def _key(self, s: Cell) -> tuple[float, float]:
        m = min(self._g(s), self._rhs(s))
        return (m + octile(self.start, s) + self.km, m)

    def _push(self, s: Cell, key: tuple[float, float]) -> None:
        self._counter += 1
        self.open[s] = (key[0], key[1], self._counter)
        heapq.heappush(self.heap, (key[0], key[1], self._counter, s))

    def _top(self) -> tuple[float, float, int, Cell] | None:
        heap, open_ = self.heap, self.open
        while heap:
            k1, k2, n, s = heap[0]
            if open_.get(s) == (k1, k2, n):
                return heap[0]
            heapq.heappop(heap)
        return None

    def _around(self, s: Cell) -> list[Cell]:
        """The in-grid 8-neighbours of ``s`` (every vertex whose edge to ``s`` may exist)."""
        return [entry[0] for entry in self._adj[s]]

    def _update_vertex(self, u: Cell) -> None:
        if u != self.goal:
            bl, g = self._bl, self.g
            best = math.inf
            if not bl[u[0]][u[1]]:
                for v, cost, a, b in self._adj[u]:
                    if bl[v[0]][v[1]] or (a is not None and (bl[a[0]][a[1]] or bl[b[0]][b[1]])):
                        continue
                    total = cost + g.get(v, math.inf)
                    if total < best:
                        best = total
            if best == math.inf:
                self.rhs.pop(u, None)
            else:
                self.rhs[u] = best
        if self.g.get(u, math.inf) != self.rhs.get(u, math.inf):
            self._push(u, self._key(u))
        else:
            self.open.pop(u, None)

    def compute_shortest_path(self) -> None:
        """Expand vertices until the start is locally consistent and no key is below it."""
        while True:
            top = self._top()
            if top is None:
                return
            k_old = (top[0], top[1])
            start = self.start
            if not (k_old < self._key(start) or self._rhs(start) != self._g(start)):
                return
            u = top[3]
            k_new = self._key(u)
            self.expansions += 1
            if k_old < k_new:
                self._push(u, k_new)
            elif self._g(u) > self._rhs(u):
                self.g[u] = self._rhs(u)
                self.open.pop(u, None)
                for s in self._around(u):
                    self._update_vertex(s)
            else:
                self.g.pop(u, None)
                for s in self._around(u) + [u]:
                    self._update_vertex(s)

    def update(self, start: Cell, blocked: np.ndarray) -> None:
        """Move the start to ``start`` and apply the new ``blocked`` grid, then repair the search."""
        start = (int(start[0]), int(start[1]))
        blocked = np.asarray(blocked, dtype=bool)
        changed = np.argwhere(blocked != self.blocked)
        if start == self.start and not len(changed):
            return
        self.start = start
        self.km += octile(self.last, start)
        self.last = start
        if len(changed):
            self.blocked = blocked.copy()
            touched: set[Cell] = set()
            for r, c in changed.tolist():
                cell = (r, c)
                self._bl[r][c] = bool(blocked[r, c])
                touched.add(cell)
                touched.update(self._around(cell))
            for cell in sorted(touched):
                self._update_vertex(cell)
        self.compute_shortest_path()

    def cost_to_goal(self, s: Cell | None = None) -> float:
        """The current shortest-path cost from ``s`` (default: the start) to the goal."""
        return self._g(self.start if s is None else s)

    def next_action(self) -> int | None:
        """The first move of a shortest path from the start (lowest action on ties), or ``None``."""
        if self.start == self.goal:
            return None
        best, best_action = math.inf, None
        for action, (dr, dc) in enumerate(DELTAS):
            if move_allowed(self.blocked, self.start, action):
                total = MOVE_COSTS[action] + self._g((self.start[0] + dr, self.start[1] + dc))
                if total < best - COST_EPS:
                    best, best_action = total, action
        return best_action if best < math.inf else None

    def path(self) -> list[Cell] | None:
        """The greedy path from the start to the goal on the current ``g`` values, or ``None``."""
        if self.cost_to_goal() == math.inf:
            return None
        cell, path = self.start, [self.start]
        limit = self.rows * self.cols
        while cell != self.goal and len(path) <= limit:
            best, nxt = math.inf, None
            for action, (dr, dc) in enumerate(DELTAS):
                if move_allowed(self.blocked, cell, action):
                    cand = (cell[0] + dr, cell[1] + dc)
                    total = MOVE_COSTS[action] + self._g(cand)
                    if total < best - COST_EPS:
                        best, nxt = total, cand
            if nxt is None:
                return None
            cell = nxt
            path.append(cell)
        return path if cell == self.goal else None


class DStarLitePolicy:
    """``dstar-lite``: D* Lite around the obstacles' current and possible next cells.

    Same blocked cells and fallbacks as :class:`AStarReplanPolicy`, but the search is
    repaired incrementally each step instead of being redone.
    """

    name = "dstar-lite"

    def __init__(self, maze: Maze | None = None, *, safe_moves: bool = True):
        self.maze = maze
        self.safe_moves = safe_moves
        self.planner: DStarLite | None = None
        self.last_source: str | None = None

    def reset(self, env: MazeEnv) -> None:
        """Start a fresh search from the episode's start cell."""
        self.planner = DStarLite(blocked_grid(env), env.agent, env.maze.goal)
        self.last_source = None

    def act(self, obs: np.ndarray, env: MazeEnv) -> int:
        """D* Lite's next move after repairing the search for the obstacles' new cells."""
        if self.planner is None:
            self.reset(env)
        self.planner.update(env.agent, blocked_grid(env))
        action = self.planner.next_action()
        if action is not None:
            self.last_source = "plan"
            return action
        action, self.last_source = _fallback(env, self.safe_moves)
        return action


# ---------------------------------------------------------------------------- registry
PLANNERS: dict[str, Callable[[Maze], Any]] = {
    "astar-static": AStarStaticPolicy,
    "astar-replan": AStarReplanPolicy,
    "dstar-lite": DStarLitePolicy,
}

#: Reward mode used for the planners' ``reward_mean`` (they do not learn from a reward).
PLANNER_REWARD = "standard"


def make_planner(name: str, maze: Maze):
    """A fresh planner policy ``name`` for ``maze``; :class:`PlannerError` for unknown names."""
    try:
        cls = PLANNERS[name]
    except KeyError:
        raise PlannerError(f"unknown planner {name!r}; choose one of {', '.join(PLANNERS)}") from None
    return cls(maze)
