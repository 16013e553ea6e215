"""``train MAZE --algo NAME --episodes N --seed S --out DIR`` and ``train --resume DIR``."""
from __future__ import annotations

import json
import sys
from pathlib import Path

from agents.config import DQN_ALGOS
from agents.jobs import RunSpec, run_jobs, train_dqn_batch, write_run_header
from agents.runs import read_run_family, read_run_yaml
from app.commands import UserError
from app.commands.common import EpisodeProgress, config_from_args, default_run_dir
from sim.families import parse_family
from sim.maze import Maze


def _print_result(out: Path, summary) -> None:
    train = json.loads((out / "train.json").read_text())
    print(f"run written to {out}")
    print(f"train: {train['episodes']} episodes, goal rate {100 * train['goal_rate']:.1f}%, {train['env_steps']} steps, {train['wall_seconds']:.1f} s")
    if summary:
        ratio = summary["path_ratio_mean"]
        print(
            f"test: {summary['episodes']} episodes, goal rate {100 * summary['goal_rate']:.1f}%, "
            f"steps {summary['steps_mean']:.1f}, path ratio {'-' if ratio is None else f'{ratio:.2f}'}"
        )


def _train(spec: RunSpec, progress: EpisodeProgress, resume: bool, every: int):
    """Train one run; DQN-family runs checkpoint to ``DIR/checkpoint/``."""
    if spec.config.algo not in DQN_ALGOS:
        return run_jobs([spec], progress)[0]
    try:
        return train_dqn_batch([spec], progress, checkpoint_dir=spec.out_dir / "checkpoint", checkpoint_every=every, resume=resume)[0]
    except KeyboardInterrupt:
        progress.close()
        print(f"interrupted; checkpoint saved. Continue with: python main.py train --resume {spec.out_dir}", file=sys.stderr)
        raise


def run(args) -> int:
    """Train one run on one maze with a progress bar, then test it and print the summary."""
    import torch

    torch.set_num_threads(1)  # tiny networks: threads cost more than they give
    if args.test_episodes < 0:
        raise UserError("--test-episodes must be 0 or more")
    if args.checkpoint_every < 1:
        raise UserError("--checkpoint-every must be at least 1")
    if args.eval_every < 0 or not 1 <= args.eval_episodes <= 1000:
        raise UserError("--eval-every must be 0 (off) or more, --eval-episodes between 1 and 1000")
    if args.resume:
        out = Path(args.resume)
        config, maze, seed = read_run_yaml(out)
        family_spec = read_run_family(out)
        if (out / "train.json").exists() and (out / "model.pt").exists():
            raise UserError(f"{out}: this run has already finished; nothing to resume")
        if config.algo not in DQN_ALGOS:
            raise UserError(f"{out}: resuming is supported for {', '.join(DQN_ALGOS)}, not {config.algo}")
        family = parse_family(family_spec) if family_spec else None
        spec = RunSpec(maze=maze, config=config, seed=seed, out_dir=out, test_episodes=0 if family else args.test_episodes,
                       family=family, family_spec=family_spec, eval_every=args.eval_every, eval_episodes=args.eval_episodes)
    else:
        family = None
        if args.mazes:
            if args.maze:
                raise UserError("give either a maze file or --mazes SPEC, not both")
            family = parse_family(args.mazes)
            if args.obs is None:
                args.obs = "local"  # a family needs the maze-independent observation
        elif not args.maze:
            raise UserError("train needs a maze file (python main.py train MAZE --algo ddqna) or --mazes SPEC")
        maze = family[0] if family else Maze.load(args.maze)
        config = config_from_args(args)
        if family and config.algo not in DQN_ALGOS:
            raise UserError(f"--mazes trains {', '.join(DQN_ALGOS)}, not {config.algo}")
        if family and config.obs != "local":
            raise UserError("--mazes needs --obs local: position observations tie a policy to one maze")
        out = Path(args.out) if args.out else default_run_dir("family" if family else maze.name, config.algo, args.seed)
        if (out / "run.yaml").exists():
            raise UserError(f"{out}: already holds a run; choose another --out, or continue it with --resume {out}")
        # A family run tests on its own mazes only if asked: generalisation is `test --mazes`.
        spec = RunSpec(maze=maze, config=config, seed=args.seed, out_dir=out, test_episodes=0 if family else args.test_episodes,
                       family=family, family_spec=args.mazes, eval_every=args.eval_every, eval_episodes=args.eval_episodes)
        write_run_header(spec)
    progress = EpisodeProgress(spec.config.episodes, f"{spec.config.algo} {spec.maze.name}", disable=args.quiet)
    try:
        summary = _train(spec, progress, bool(args.resume), args.checkpoint_every)
    finally:
        progress.close()
    _print_result(out, summary)
    return 0
