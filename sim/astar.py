"""A* on the static walls (docs/algorithm.md, section 4) and the per-maze guidance table.

Moves are the eight of ``sim.constants`` with the corner rule: a diagonal is allowed only
when both orthogonal cells it passes are inside the grid and free. Orthogonal moves cost 1,
diagonal moves sqrt(2); the heuristic is the octile distance, which is exact on an empty grid
and so admissible and consistent.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from sim.constants import DELTAS, MOVE_COSTS, Cell
from sim.moves import FREE, classify_move, static_moves

SQRT2 = math.sqrt(2.0)
#: Costs closer than this are the same cost (sums of 1 and sqrt(2) in another order).
COST_EPS = 1e-9


def move_allowed(blocked, cell: Cell, action: int) -> bool:
    """True when ``action`` from ``cell`` is a free move on ``blocked`` (``sim.moves``' rule)."""
    return classify_move(blocked, cell, action) == FREE


def neighbours(blocked, cell: Cell) -> list[tuple[int, Cell, float]]:
    """Every allowed move from ``cell`` as ``(action, next_cell, cost)``, in action order.

    ``blocked`` is a bool grid; pass it as a nested list (``array.tolist()``) in hot loops."""
    return [(action, target, MOVE_COSTS[action]) for action, target in static_moves(blocked, cell)]


def octile(a: Cell, b: Cell) -> float:
    """Octile distance: the cost of the shortest 8-connected path on an empty grid."""
    dr, dc = abs(a[0] - b[0]), abs(a[1] - b[1])
    return max(dr, dc) + (SQRT2 - 1.0) * min(dr, dc)


def path_cost(path: list[Cell]) -> float:
    """Sum of the move costs along ``path`` (1 per orthogonal, sqrt(2) per diagonal step)."""
    return sum(SQRT2 if (a[0] != b[0] and a[1] != b[1]) else 1.0 for a, b in zip(path, path[1:]))


def astar(
    walls: np.ndarray,
    start: Cell,
    goal: Cell,
    on_expand: Callable[[Cell, list[Cell]], None] | None = None,
    *,
    all_ties: bool = False,
) -> list[Cell] | None:
    """A shortest path from ``start`` to ``goal`` (both inclusive) on ``walls``, or ``None``.

    Ties in f are broken by lower h, then by insertion order, so the result is deterministic.
    This is the planners' and the generator's search; what the app and ``plan`` draw is
    :func:`shortest_path`, which may be another path of the same cost.
    ``on_expand(cell, pushed)``, when given, hears each expansion: the cell moved to the closed
    set and the cells it put on the frontier (``search_trace`` records them for the editor).
    With ``all_ties`` the search does not stop at the goal but goes on closing every frontier
    cell whose f is not above the path's cost, so each cell of every shortest path is closed.
    """
    walls = np.asarray(walls, dtype=bool)
    start, goal = (int(start[0]), int(start[1])), (int(goal[0]), int(goal[1]))
    if walls[start] or walls[goal]:
        return None
    walls_list = walls.tolist()
    g_cost = {start: 0.0}
    parent: dict[Cell, Cell] = {}
    counter = 0
    frontier = [(octile(start, goal), octile(start, goal), counter, start)]
    closed: set[Cell] = set()
    found: list[Cell] | None = None
    found_cost = math.inf
    while frontier:
        f, _, _, cell = heapq.heappop(frontier)
        if cell in closed:
            continue
        if f > found_cost + COST_EPS:
            break  # all_ties: every cell that could lie on a shortest path is closed
        if cell == goal:
            if found is None:
                found, found_cost = [cell], f
                while cell in parent:
                    cell = parent[cell]
                    found.append(cell)
                found.reverse()
            if not all_ties:
                return found
            continue  # the goal itself is taken, not expanded
        closed.add(cell)
        base = g_cost[cell]
        pushed: list[Cell] = []
        for _, nxt, cost in neighbours(walls_list, cell):
            new_g = base + cost
            if nxt not in closed and new_g < g_cost.get(nxt, math.inf) - COST_EPS:
                g_cost[nxt] = new_g
                parent[nxt] = cell
                h = octile(nxt, goal)
                counter += 1
                heapq.heappush(frontier, (new_g + h, h, counter, nxt))
                pushed.append(nxt)
        if on_expand is not None:
            on_expand(cell, pushed)
    return found


def shortest_path(walls: np.ndarray, start: Cell, goal: Cell) -> list[Cell] | None:
    """THE shortest path from ``start`` to ``goal`` that every view draws (the editor, its A*
    search, the train view, replay, ``plan``, ``screenshot``), or ``None``.

    A maze often has several shortest paths of one cost; a lesson needs one. This is the path
    the agent's A* guidance follows (``GuidanceTable.path``): from each cell the move that
    keeps the cost shortest, the lowest action index (``sim.constants``: N, NE, E, ...) among
    moves of equal cost. The train view draws the same table's path from the agent's cell.
    """
    walls = np.asarray(walls, dtype=bool)
    start = (int(start[0]), int(start[1]))
    if not (0 <= start[0] < walls.shape[0] and 0 <= start[1] < walls.shape[1]) or walls[start]:
        return None
    return GuidanceTable(walls, goal).path(start)


@dataclass(frozen=True)
class SearchTrace:
    """An A* search step by step: ``expanded[k]`` is the cell closed at step k and ``pushed[k]``
    the cells step k put on the frontier; ``path`` is :func:`shortest_path` (through closed cells)."""

    expanded: tuple[Cell, ...]
    pushed: tuple[tuple[Cell, ...], ...]
    path: list[Cell] | None

    def at(self, k: int) -> tuple[set[Cell], set[Cell]]:
        """(closed set, frontier) after the first ``k`` expansions (the start alone on the frontier at 0)."""
        closed = set(self.expanded[:k])
        frontier = {self.expanded[0]} if self.expanded and k == 0 else set()
        for cells in self.pushed[:k]:
            frontier.update(cells)
        return closed, frontier - closed


def search_trace(walls: np.ndarray, start: Cell, goal: Cell) -> SearchTrace:
    """Run ``astar`` and record every expansion (the editor's "A* search" animation).

    The search closes every cell that could lie on a shortest path (``all_ties``), so the path
    it shows, :func:`shortest_path` like every other view's, runs through closed cells only."""
    expanded: list[Cell] = []
    pushed: list[tuple[Cell, ...]] = []

    def record(cell: Cell, cells: list[Cell]) -> None:
        expanded.append(cell)
        pushed.append(tuple(cells))

    found = astar(walls, start, goal, on_expand=record, all_ties=True)
    return SearchTrace(tuple(expanded), tuple(pushed), shortest_path(walls, start, goal) if found else None)


def costs_to_goal(walls: np.ndarray, goal: Cell) -> np.ndarray:
    """The shortest path cost from every cell to ``goal`` on ``walls`` (``inf`` where it cannot be
    reached, and everywhere when the goal is a wall): one Dijkstra run from the goal."""
    blocked = np.asarray(walls, dtype=bool)
    rows, cols = blocked.shape
    costs = [[math.inf] * cols for _ in range(rows)]  # lists: numpy's scalar indexing is slow here
    goal = (int(goal[0]), int(goal[1]))
    if not blocked[goal]:
        walls_list = blocked.tolist()
        costs[goal[0]][goal[1]] = 0.0
        frontier = [(0.0, goal)]
        while frontier:
            cost, cell = heapq.heappop(frontier)
            if cost > costs[cell[0]][cell[1]] + COST_EPS:
                continue
            for _, nxt, step in neighbours(walls_list, cell):
                if cost + step < costs[nxt[0]][nxt[1]] - COST_EPS:
                    costs[nxt[0]][nxt[1]] = cost + step
                    heapq.heappush(frontier, (cost + step, nxt))
    return np.array(costs, dtype=float).reshape(rows, cols)


class GuidanceTable:
    """The A* next action and cost-to-goal for every cell, from one Dijkstra run from the goal.

    Moves are symmetric (a diagonal's corner cells are the same in both directions), so the
    cost-to-goal from the reverse search equals the A* path cost from each cell. Lookups are
    O(1): the trainer asks for the guidance action at every step.
    """

    def __init__(self, walls: np.ndarray, goal: Cell):
        self.walls = np.asarray(walls, dtype=bool)
        self.goal = (int(goal[0]), int(goal[1]))
        rows, cols = self.walls.shape
        self.costs = costs_to_goal(self.walls, self.goal)
        #: next action per cell, -1 where the goal is unreachable or at the goal itself
        self.actions = np.full((rows, cols), -1, dtype=np.int8)
        if self.walls[self.goal]:
            return
        walls_list = self.walls.tolist()
        for r in range(rows):
            for c in range(cols):
                if (r, c) == self.goal or not np.isfinite(self.costs[r, c]):
                    continue
                best, best_action = math.inf, -1
                for action, nxt, step in neighbours(walls_list, (r, c)):
                    total = step + self.costs[nxt]
                    if total < best - COST_EPS:  # lowest action index wins ties
                        best, best_action = total, action
                self.actions[r, c] = best_action
        self._action_list = self.actions.tolist()

    def action(self, cell: Cell) -> int | None:
        """The next A* action from ``cell``, or ``None`` at the goal, on a wall, or when unreachable."""
        if not hasattr(self, "_action_list"):
            return None
        action = self._action_list[cell[0]][cell[1]]
        return None if action < 0 else action

    def cost(self, cell: Cell) -> float:
        """Shortest path cost from ``cell`` to the goal (``inf`` when unreachable)."""
        return float(self.costs[cell[0], cell[1]])

    def path(self, cell: Cell) -> list[Cell] | None:
        """The path the table's actions trace from ``cell`` to the goal, or ``None``."""
        cell = (int(cell[0]), int(cell[1]))
        if not np.isfinite(self.costs[cell]):
            return None
        path = [cell]
        while cell != self.goal:
            dr, dc = DELTAS[int(self.actions[cell])]
            cell = (cell[0] + dr, cell[1] + dc)
            path.append(cell)
        return path
