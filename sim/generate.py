"""Random solvable mazes, and the paper's eleven environments generated in sequence.

Like Gymnasium's FrozenLake generator, ``generate_maze`` draws a grid and retries until the
maze meets every rule (solvable, start and goal far apart, room for the obstacles), so the
same seed always gives the same maze.
"""

from __future__ import annotations

import math

import numpy as np

from sim.astar import astar
from sim.constants import MAX_SIZE, MIN_SIZE, Cell
from sim.maze import DynamicObstacle, Maze
from sim.motions import MOTIONS

#: Wall density of the shipped mazes, chosen by measurement (docs/design.md, "The rules"): at 0.25
#: the start is often boxed in (two or fewer safe moves), early exploration dies within one or
#: two steps and the agents' training goal rates stay far below the paper's Table 6; at 0.20
#: DDQNA's training goal rates land in the paper's 50-80 % range.
DEFAULT_DENSITY = 0.2
#: Start and goal are at least this fraction of the grid diagonal apart (Euclidean).
MIN_START_GOAL_FRACTION = 0.6
MAX_ATTEMPTS = 10_000
PLACEMENTS = ("random", "on_path")


def _draw_obstacles(
    rng: np.random.Generator,
    walls: np.ndarray,
    start: Cell,
    goal: Cell,
    path: list[Cell],
    n: int,
    placement: str,
) -> list[Cell] | None:
    if placement == "on_path":
        third = len(path) // 3
        middle = [cell for cell in path[third : len(path) - third] if cell not in (start, goal)]
        candidates = middle
    else:
        rows, cols = walls.shape
        candidates = [
            (r, c)
            for r in range(rows)
            for c in range(cols)
            if not walls[r, c]
            and max(abs(r - start[0]), abs(c - start[1])) >= 2
            and max(abs(r - goal[0]), abs(c - goal[1])) >= 2
        ]
    if len(candidates) < n:
        return None
    picks = rng.choice(len(candidates), size=n, replace=False)
    return [candidates[int(i)] for i in picks]


def generate_maze(
    rows: int,
    cols: int,
    *,
    density: float = DEFAULT_DENSITY,
    n_dynamic: int = 1,
    seed: int = 0,
    placement: str = "random",
    motion: str = "random_walk",
    name: str | None = None,
) -> Maze:
    """A random solvable maze; the same arguments always give the same maze.

    Start and goal are free cells at least 0.6 x the grid diagonal apart. ``placement``
    ``random`` starts each obstacle on a free cell at least 2 cells (Chebyshev) from start and
    goal; ``on_path`` starts it on the middle third of the static shortest path.
    """
    if not (MIN_SIZE <= rows <= MAX_SIZE and MIN_SIZE <= cols <= MAX_SIZE):
        raise ValueError(f"rows and cols must be between {MIN_SIZE} and {MAX_SIZE}, got {rows}x{cols}")
    if not 0.0 <= density < 1.0:
        raise ValueError(f"density must be in [0, 1), got {density}")
    if n_dynamic < 0:
        raise ValueError(f"n_dynamic must be >= 0, got {n_dynamic}")
    if placement not in PLACEMENTS:
        raise ValueError(f"placement must be one of {PLACEMENTS}, got {placement!r}")
    drawable = [name for name, kind in MOTIONS.items() if not kind.needs_waypoints]
    if motion not in drawable:
        # a patrol needs waypoints, which the generator does not draw: the maze could not be saved and loaded
        raise ValueError(f"motion must be one of {', '.join(drawable)}, got {motion!r}")
    rng = np.random.default_rng(seed)
    min_distance = MIN_START_GOAL_FRACTION * math.hypot(rows - 1, cols - 1)
    for _ in range(MAX_ATTEMPTS):
        walls = rng.random((rows, cols)) < density
        free = np.argwhere(~walls)
        if len(free) < 2 + n_dynamic:
            continue
        start = tuple(int(v) for v in free[rng.integers(len(free))])
        far = [tuple(int(v) for v in cell) for cell in free if math.dist(cell, start) >= min_distance]
        if not far:
            continue
        goal = far[int(rng.integers(len(far)))]
        path = astar(walls, start, goal)
        if path is None:
            continue
        cells = _draw_obstacles(rng, walls, start, goal, path, n_dynamic, placement)
        if cells is None:
            continue
        obstacles = [DynamicObstacle(cell, motion) for cell in cells]
        return Maze(walls, start, goal, obstacles, name=name or f"random-{rows}x{cols}-s{seed}", seed=seed)
    raise ValueError(
        f"no solvable {rows}x{cols} maze at density {density} in {MAX_ATTEMPTS} attempts; lower the density"
    )


def paper_suite(seed: int = 2024, density: float = DEFAULT_DENSITY) -> list[Maze]:
    """The paper's eleven environments, generated in sequence from one seed.

    env-01 ... env-08: 10x10 with one random-walk obstacle. env-09, env-10, env-11: 12x12,
    15x15 and 18x18, each as ``-k1``, ``-k2``, ``-k3`` variants with 1, 2 and 3 obstacles on the
    same walls, start and goal (the k-obstacle variant keeps the first k obstacles).
    """
    rng = np.random.default_rng(seed)
    mazes = []
    for i in range(1, 9):
        maze_seed = int(rng.integers(2**31))
        mazes.append(generate_maze(10, 10, density=density, n_dynamic=1, seed=maze_seed, name=f"env-{i:02d}"))
    for i, size in zip((9, 10, 11), (12, 15, 18)):
        maze_seed = int(rng.integers(2**31))
        full = generate_maze(size, size, density=density, n_dynamic=3, seed=maze_seed)
        for k in (1, 2, 3):
            mazes.append(
                Maze(
                    full.walls,
                    full.start,
                    full.goal,
                    full.obstacles[:k],
                    name=f"env-{i:02d}-k{k}",
                    seed=maze_seed,
                )
            )
    return mazes
