"""``plan``: print the static A* path of a maze and its cost."""

from __future__ import annotations

from sim.astar import astar, path_cost
from sim.maze import Maze
from sim.names import printable


def run(args) -> int:
    """Load the maze and print its A* path, one cell per step, and the cost."""
    maze = Maze.load(args.maze)
    path = astar(maze.walls, maze.start, maze.goal)
    assert path is not None  # Maze.load guarantees the goal is reachable
    rows = maze.grid_rows()
    grid = [list(row) for row in rows]
    for cell in path[1:-1]:
        grid[cell[0]][cell[1]] = "*"
    print(
        f"maze {printable(maze.name)}: {maze.rows}x{maze.cols}, start {list(maze.start)}, goal {list(maze.goal)}"
    )
    print("path: " + " -> ".join(f"({r},{c})" for r, c in path))
    print(f"steps: {len(path) - 1}")
    print(f"cost: {path_cost(path):.4f}")
    print("\n".join("".join(row) for row in grid))
    return 0
