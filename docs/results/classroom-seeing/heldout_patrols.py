"""The mask's corner rule (``mask_corner_stay``) on mazes made after it was written (``README.md``
here, "Held out with patrols, and a diagonal that stays").

The four validation mazes and the ten held-out ones (``heldout.py``) have random walkers, which
seldom stand on the corner of the agent's diagonal, so neither tells the rule from the default.
These are generated after the rule, with patrols, in two sets of ten (``SETS``): ``main.py
generate`` (12 x 12, obstacles on the middle third of the shortest path), then each obstacle made
a patrol to a free cell a few steps away (the first such cell in a shuffled order, by the
maze's seed; one that gives no valid patrol is tried after another). "Steps" are 4-neighbour
steps, and two patrols may share a waypoint: the mazes were made so, and are kept as made. ``heldout-patrols`` (a fifth
walls, two patrols to a cell 3 to 6 steps away, seeds 9401 to 9410) turned out easy: every
learner reached the goal in every test. ``heldout-patrols-dense`` was made after that, to be
harder (three tenths walls, three patrols to a cell 2 to 4 steps away, seeds 9501 to 9510).
Results land in ``<set>/<target>/`` as they are made (``measure.py``: ``test --seed 0
--episodes 100``), 2 seeds for a learner; a rerun skips what is there.

    .venv/bin/python docs/results/classroom-seeing/heldout_patrols.py [TARGET ...]
"""

from __future__ import annotations

import sys

import numpy as np
import yaml
from heldout import generate_once, summary
from measure import HERE, ROOT, measure_into

#: set folder -> (maze seeds, wall density, patrols, their waypoint's steps away (least, most))
SETS = {
    "heldout-patrols": (range(9401, 9411), 0.2, 2, (3, 6)),
    "heldout-patrols-dense": (range(9501, 9511), 0.3, 3, (2, 4)),
}
SEEDS = (0, 1)
TARGETS: dict[str, tuple[list[str] | None, tuple[int, ...]]] = {
    "astar-static": (None, (0,)),
    "astar-replan": (None, (0,)),
    "classroom": (["--preset", "classroom"], SEEDS),
    "classroom-corner-stay": (["--preset", "classroom", "--set", "mask_corner_stay=true"], SEEDS),
}


def _steps_from(walls: np.ndarray, start: tuple[int, int]) -> dict[tuple[int, int], int]:
    """Breadth-first 4-neighbour steps from ``start`` over free cells."""
    seen, frontier = {start: 0}, [start]
    while frontier:
        nxt = []
        for r, c in frontier:
            for dr, dc in ((1, 0), (-1, 0), (0, 1), (0, -1)):
                cell = (r + dr, c + dc)
                if 0 <= cell[0] < walls.shape[0] and 0 <= cell[1] < walls.shape[1] and not walls[cell]:
                    if cell not in seen:
                        seen[cell] = seen[(r, c)] + 1
                        nxt.append(cell)
        frontier = nxt
    return seen


def _with_patrols(path, seed: int, steps_away: tuple[int, int]) -> None:
    """Rewrite the generated maze at ``path`` with each obstacle a patrol (see the docstring)."""
    if str(ROOT) not in sys.path:
        sys.path.insert(0, str(ROOT))
    from sim.maze import Maze, MazeError

    data = yaml.safe_load(path.read_text())
    maze = Maze.load(path)
    rng = np.random.default_rng(seed)
    taken = {maze.start, maze.goal} | {o.cell for o in maze.obstacles}
    entries = []
    for obstacle in maze.obstacles:
        steps = _steps_from(maze.walls, obstacle.cell)
        least, most = steps_away
        options = [cell for cell, n in steps.items() if least <= n <= most and cell not in taken]
        for k in rng.permutation(len(options)):
            entry = {
                "cell": list(obstacle.cell),
                "motion": "patrol",
                "waypoints": [list(obstacle.cell), list(options[k])],
            }
            try:
                Maze.from_dict({**data, "dynamic_obstacles": entries + [entry]}, source=str(path))
            except MazeError:
                continue
            entries.append(entry)
            break
        else:
            raise SystemExit(f"{path}: no patrol found for the obstacle at {obstacle.cell}")
    Maze.from_dict({**data, "dynamic_obstacles": entries}, source=str(path)).save(path)


def mazes(folder, seeds, density: float, patrols: int, steps_away: tuple[int, int]) -> list:
    """A set's patrol mazes, made the first time (never overwritten)."""
    maze_folder = folder / "mazes"
    for seed in seeds:
        path = maze_folder / f"patrol-{seed}.yaml"
        made = generate_once(
            path,
            *("--rows", "12", "--cols", "12", "--dynamic", str(patrols), "--density", str(density)),
            *("--placement", "on_path", "--seed", str(seed)),
        )
        if made:
            _with_patrols(path, seed, steps_away)
    return sorted(maze_folder.glob("patrol-*.yaml"))


if __name__ == "__main__":
    import torch

    torch.set_num_threads(1)
    for name, (seeds, density, patrols, steps_away) in SETS.items():
        folder = HERE / name
        found = mazes(folder, seeds, density, patrols, steps_away)
        for target in sys.argv[1:] or list(TARGETS):
            train, train_seeds = TARGETS[target]
            for seed in train_seeds:
                for maze in found:
                    measure_into(folder, target, train, maze, seed)
        print(name)
        summary(found, folder, TARGETS)
