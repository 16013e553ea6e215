"""Can the move mask ever let an agent through a maze? For each cell a maze's first obstacle
may stand on: is there a route from the start to the goal that keeps out of every cell the mask
rules out with the obstacle there (its cell and each cell it may enter next)?

    python docs/results/classroom-seeing/mask_routes.py saves/mazes/classroom/painted-spiral.yaml

prints how many of the obstacle's cells leave such a route open. Where none does, an agent that
keeps to the mask cannot reach the goal at all; it gets through only where the mask gives way
(no safe move left, or ``mask_patience``).
"""

from __future__ import annotations

import sys
from collections import deque
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[3]))

from sim.env import MazeEnv  # noqa: E402  (needs the root on sys.path)
from sim.maze import Maze  # noqa: E402
from sim.moves import move_target  # noqa: E402


def open_cells(maze: Maze) -> list[tuple[int, int]]:
    """The cells of the first obstacle with which a mask-safe route from start to goal exists."""
    masked, static = MazeEnv(maze, mask_obstacles=True), MazeEnv(maze)
    masked.reset(seed=0)
    rows, cols = maze.shape
    found = []
    for cell in [(r, c) for r in range(rows) for c in range(cols) if not maze.walls[r, c]]:
        if cell in (maze.start, maze.goal):
            continue
        masked.obstacle_cells[0] = cell
        danger = {cell, *masked.obstacle_next_cells()}
        seen, todo = {maze.start}, deque([maze.start])
        while todo:
            here = todo.popleft()
            for action in map(int, static.action_mask(here).nonzero()[0]):
                there = move_target(here, action)
                if there not in danger and there not in seen:
                    seen.add(there)
                    todo.append(there)
        if maze.goal in seen:
            found.append(cell)
    return found


if __name__ == "__main__":
    for name in sys.argv[1:]:
        maze = Maze.load(name)
        cells = open_cells(maze)
        free = int((~maze.walls).sum()) - 2
        print(f"{maze.name}: {len(cells)} of {free} obstacle cells leave a mask-safe route open: {cells}")
