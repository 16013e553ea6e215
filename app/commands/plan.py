"""``plan``: print the static A* path of a maze and its cost."""

from __future__ import annotations

import argparse

from infra.names import printable

#: What ``main.py --help`` says the command does.
HELP = "print the A* path and its cost"


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The ``plan`` command's arguments."""
    p.add_argument("maze", help="the maze file")


def run(args) -> int:
    """Load the maze and print its A* path, one cell per step, and the cost."""
    # numpy and yaml: not loaded while the command line is parsed
    from sim.astar import path_cost, shortest_path
    from sim.maze import Maze

    maze = Maze.load(args.maze)
    path = shortest_path(maze.walls, maze.start, maze.goal)  # the path the app draws too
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
