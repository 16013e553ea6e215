"""``train MAZE --algo NAME --episodes N --seed S --out DIR``: train, test, write the run."""
from __future__ import annotations

import json
from pathlib import Path

from agents.jobs import RunSpec, run_jobs
from app.commands import UserError
from app.commands.common import EpisodeProgress, config_from_args, default_run_dir
from sim.maze import Maze


def run(args) -> int:
    """Train one run on one maze with a progress bar, then test it and print the summary."""
    import torch

    torch.set_num_threads(1)  # tiny networks: threads cost more than they give
    if args.resume:
        raise UserError("--resume is not yet available")
    if args.mazes:
        raise UserError("--mazes (training on a maze family) is not yet available")
    if not args.maze:
        raise UserError("train needs a maze file: python main.py train MAZE --algo ddqna")
    if args.test_episodes < 0:
        raise UserError("--test-episodes must be 0 or more")
    maze = Maze.load(args.maze)
    config = config_from_args(args)
    out = Path(args.out) if args.out else default_run_dir(maze, config.algo, args.seed)
    if (out / "run.yaml").exists():
        raise UserError(f"{out}: already holds a run; choose another --out or delete it")
    spec = RunSpec(maze=maze, config=config, seed=args.seed, out_dir=out, test_episodes=args.test_episodes)
    progress = EpisodeProgress(config.episodes, f"{config.algo} {maze.name}", disable=args.quiet)
    try:
        summary = run_jobs([spec], progress)[0]
    finally:
        progress.close()
    train = json.loads((out / "train.json").read_text())
    print(f"run written to {out}")
    print(f"train: {train['episodes']} episodes, goal rate {100 * train['goal_rate']:.1f}%, {train['env_steps']} steps, {train['wall_seconds']:.1f} s")
    if summary:
        ratio = summary["path_ratio_mean"]
        print(
            f"test: {summary['episodes']} episodes, goal rate {100 * summary['goal_rate']:.1f}%, "
            f"steps {summary['steps_mean']:.1f}, path ratio {'-' if ratio is None else f'{ratio:.2f}'}"
        )
    return 0
