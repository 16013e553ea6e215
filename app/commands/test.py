"""``test DIR ...`` (a trained run) or ``test PLANNER --maze M ... --out DIR``: write test.json."""
from __future__ import annotations

from pathlib import Path

from agents.evaluate import evaluate, evaluate_family, write_test_json
from agents.runs import load_run
from app.commands import UserError
from sim.families import parse_family
from sim.maze import Maze

PLANNER_NAMES = ("astar-static", "astar-replan", "dstar-lite")


def print_summary(summary: dict) -> None:
    """One line of the key test figures."""
    ratio = summary["path_ratio_mean"]
    reasons = ", ".join(f"{k} {v}" for k, v in summary["end_reasons"].items() if v)
    print(
        f"{summary['algo']} on {summary['maze']}: goal rate {100 * summary['goal_rate']:.1f}% over {summary['episodes']} episodes, "
        f"steps {summary['steps_mean']:.1f} +- {summary['steps_sd']:.1f}, path ratio {'-' if ratio is None else f'{ratio:.2f}'} ({reasons})"
    )


def run(args) -> int:
    """Test a run folder or a planner; write test.json and print the summary."""
    if args.episodes < 1:
        raise UserError("--episodes must be at least 1")
    if args.target in PLANNER_NAMES:
        from agents.planners import run_planner_test

        if not args.out:
            raise UserError(f"test {args.target} needs --out DIR")
        if args.mazes:
            from agents.planners import make_planner

            summary = evaluate_family(lambda m: make_planner(args.target, m), parse_family(args.mazes), episodes=args.episodes,
                                      seed=args.seed, algo=args.target, family=args.mazes, reward="standard")
            write_test_json(args.out, summary)
            print_summary(summary)
            return 0
        if not args.maze:
            raise UserError(f"test {args.target} needs --maze MAZE (or --mazes SPEC)")
        summary = run_planner_test(args.target, args.maze, args.episodes, args.seed, args.out)
        print_summary(summary)
        print(f"wrote {Path(args.out) / 'test.json'}")
        return 0
    run_dir = Path(args.target)
    if not run_dir.exists() and not any(sep in args.target for sep in "/\\"):
        raise UserError(f"{args.target}: neither a run folder nor a planner ({', '.join(PLANNER_NAMES)})")
    loaded = load_run(run_dir)
    cfg = loaded.config
    out = Path(args.out) if args.out else run_dir
    if args.mazes:
        if cfg.obs != "local":
            raise UserError(f"{run_dir}: a '{cfg.obs}' observation run cannot be tested on other mazes; train with --obs local")
        summary = evaluate_family(loaded.policy, parse_family(args.mazes), episodes=args.episodes, seed=args.seed, algo=cfg.algo,
                                  family=args.mazes, reward=cfg.reward, **cfg.env_options())
        write_test_json(out, summary)
        print_summary(summary)
        print(f"wrote {out / 'test.json'}")
        return 0
    maze = Maze.load(args.maze) if args.maze else loaded.maze
    policy = loaded.policy(maze)
    result = evaluate(
        policy, maze, episodes=args.episodes, seed=args.seed, algo=cfg.algo, reward=cfg.reward, **cfg.env_options(),
    )
    write_test_json(out, result.summary, result.episodes)
    print_summary(result.summary)
    print(f"wrote {out / 'test.json'}")
    return 0
