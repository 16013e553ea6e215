"""Where the seeing agent's long paths come from (docs/results/findings/seeing-agent.md).

For a run and a maze family: 10 test episodes per maze (seed = the maze's index, the draws of
``measure.sh``'s test at test seed 0, so the goal count is the test's), and over the goal episodes the
steps beyond the shortest path, split into immediate back-and-forth moves (A B A) and steps
onto a cell visited more than 3 times (where the visit window, count / 3 capped at 1, stops
changing); and, over the goal episodes longer than twice the shortest path, the share of their
steps within 2 cells of an obstacle.

Usage: python docs/results/scripts/seeing-agent/long_paths.py RUN_DIR FAMILY_SPEC
"""

from __future__ import annotations

import collections
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[4]))

from agents.runs.evaluate import evaluate, shortest_path_steps  # noqa: E402
from agents.runs.folder import load_run  # noqa: E402
from sim.families import parse_family  # noqa: E402


def main(run_dir: str, spec: str) -> None:
    """Print the split of the excess steps for ``run_dir`` on the family ``spec``."""
    run = load_run(run_dir)
    cfg = run.config
    goal_episodes = long_episodes = excess = back_and_forth = saturated = 0
    long_steps = long_near = 0
    for index, maze in enumerate(parse_family(spec)):
        result = evaluate(
            run.policy(maze),
            maze,
            episodes=10,
            seed=index,
            algo=cfg.algo,
            reward=cfg.reward,
            **cfg.env_options(),  # the run's observation, mask and visit cap, as its test uses
        )
        shortest = shortest_path_steps(maze)
        for episode in result.episodes:
            if episode["reason"] != "goal":
                continue
            path = [tuple(cell) for cell in episode["path"]]
            steps = len(path) - 1
            goal_episodes += 1
            excess += steps - shortest
            back_and_forth += sum(1 for i in range(2, len(path)) if path[i] == path[i - 2])
            visits: collections.Counter = collections.Counter()
            for cell in path:
                visits[cell] += 1
                saturated += visits[cell] > 3
            if steps > 2 * shortest:
                long_episodes += 1
                long_steps += len(path)
                trails = episode["obstacle_paths"]
                long_near += sum(
                    any(max(abs(cell[0] - t[i][0]), abs(cell[1] - t[i][1])) <= 2 for t in trails)
                    for i, cell in enumerate(path)
                )
    print(f"goal episodes {goal_episodes}, longer than twice the shortest path {long_episodes}")
    print(
        f"steps beyond the shortest paths {excess}: back-and-forth {back_and_forth}, onto cells visited > 3 times {saturated}"
    )
    print(f"steps of the long episodes within 2 cells of an obstacle: {long_near} of {long_steps}")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
