"""The headless demo job (``python main.py --no-display``, or ``make run`` without a display):
generate the default maze, train DDQNA, test it, write the run and a screenshot, print the
test summary.
"""

from __future__ import annotations

import argparse

from agents.learning.config import EVAL_EPISODES, EVAL_EVERY, AgentConfig
from agents.runs.folder import RUNS_ROOT, run_name
from agents.runs.jobs import RunSpec, run_jobs
from app.commands import screenshot
from app.commands.common import EpisodeProgress
from app.commands.evaluate.work import print_summary
from sim.generate import DEFAULT_DENSITY, generate_maze

DEMO_EPISODES = 2000
DEMO_SEED = 0
DEMO_TEST_EPISODES = 100
#: The greedy test every this many episodes, written to the run's ``eval.csv`` (the train command's default).
DEMO_EVAL_EVERY = EVAL_EVERY


def run(args) -> int:
    """Run the demo job and print where its files are."""
    maze = generate_maze(10, 10, density=DEFAULT_DENSITY, n_dynamic=1, seed=DEMO_SEED, name="demo-10x10")
    config = AgentConfig.for_algo("ddqna", episodes=DEMO_EPISODES)
    out = RUNS_ROOT / run_name(maze.name, config.algo, DEMO_SEED)
    print(
        f"demo: training DDQNA on a generated {maze.rows}x{maze.cols} maze for {DEMO_EPISODES} episodes -> {out}"
    )
    maze.save(out / "maze.yaml")
    progress = EpisodeProgress(config.episodes, "ddqna demo")
    try:
        summary = run_jobs(
            [
                RunSpec(
                    maze=maze,
                    config=config,
                    seed=DEMO_SEED,
                    out_dir=out,
                    test_episodes=DEMO_TEST_EPISODES,
                    eval_every=DEMO_EVAL_EVERY,
                    eval_episodes=EVAL_EPISODES,
                )
            ],
            progress,
        )[0]
    finally:
        progress.close()
    shot = out / "plots" / "maze.png"
    screenshot.run(argparse.Namespace(maze=str(out / "maze.yaml"), run=str(out), out=str(shot), cell=48))
    print(f"screenshot: {shot}")
    if summary:
        print_summary(summary)
    print(f"run folder: {out}")
    return 0
