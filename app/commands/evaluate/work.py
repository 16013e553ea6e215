"""``test DIR ...`` (a trained run) or ``test PLANNER --maze M ... --out DIR``: write test.json."""

from __future__ import annotations

from pathlib import Path

from agents.baselines.planners import make_planner
from agents.errors import AgentError
from agents.runs.evaluate import check_test_size, evaluate, evaluate_family, run_planner_test, write_test_json
from agents.runs.folder import RUNS_ROOT, check_network_fits, load_run, write_json
from agents.runs.jobs import EXTRA_TEST_FILES
from agents.runs.lock import FolderLock, busy_error, lock_holder
from agents.runs.shipped import SHIPPED_AGENTS, is_shipped, shipped_agent_dir
from app.commands import UserError
from infra.names import printable
from sim.families import parse_family
from sim.maze import Maze

PLANNER_NAMES = ("astar-static", "astar-replan", "dstar-lite")


def print_summary(summary: dict) -> None:
    """One line of the key test figures."""
    ratio = summary["path_ratio_mean"]
    median = summary.get("path_ratio_median")  # families only
    reasons = ", ".join(f"{k} {v}" for k, v in summary["end_reasons"].items() if v)
    if median is not None:
        reasons += f"; path ratio median {median:.2f}, {100 * summary['path_ratio_over_2']:.1f}% over 2"
    print(
        f"{printable(summary['algo'])} on {printable(summary['maze'])}: goal rate {100 * summary['goal_rate']:.1f}% over {summary['episodes']} episodes, "
        f"steps {summary['steps_mean']:.1f} +- {summary['steps_sd']:.1f}, path ratio {'-' if ratio is None else f'{ratio:.2f}'} ({reasons})"
    )


def run(args) -> int:
    """Test a run folder or a planner; write test.json and print the summary."""
    if args.episodes < 1:
        raise UserError("--episodes must be at least 1")
    if args.target in PLANNER_NAMES:
        if getattr(args, "mode", "greedy") != "greedy":
            raise UserError(f"{args.target} is a planner: it has no test mode but greedy")
        if not args.out:
            raise UserError(f"test {args.target} needs --out DIR")
        _read_inputs(args)  # bad input is refused before the lock makes --out
        if args.family is None and args.loaded_maze is None:
            raise UserError(f"test {args.target} needs --maze MAZE (or --mazes SPEC)")
        if args.family is None:
            check_test_size(args.episodes, 1000)
        with FolderLock(args.out, clean_temps=False):
            return _test_planner(args, 0 if args.seed is None else args.seed)
    run_dir = shipped_agent_dir(args.target) or Path(args.target)
    if not run_dir.exists() and not any(sep in args.target for sep in "/\\"):
        raise UserError(
            f"{args.target}: neither a run folder, a planner ({', '.join(PLANNER_NAMES)}) "
            f"nor a shipped agent ({', '.join(SHIPPED_AGENTS)})"
        )
    try:
        loaded = load_run(run_dir)
    except AgentError:
        holder = lock_holder(run_dir)
        if holder is not None:  # still training: "model.pt: missing" sent people looking for a lost file
            raise busy_error(run_dir, holder) from None
        raise
    out = Path(args.out) if args.out else _default_out(args.target, run_dir)
    _read_inputs(args)
    if args.family is None:
        check_test_size(args.episodes, loaded.config.max_steps)
    if args.family is not None and loaded.config.obs != "local":
        raise UserError(
            f"{run_dir}: a '{loaded.config.obs}' observation run cannot be tested on other mazes; train with --obs local"
        )
    if args.loaded_maze is not None:
        check_network_fits(loaded, args.loaded_maze)
    with FolderLock(out, clean_temps=False):  # a run being trained (or tested) by another process is refused
        # the run's own seed unless told otherwise: the seed its training-time test used
        return _test_run(args, loaded, out, loaded.seed if args.seed is None else args.seed)


def _read_inputs(args) -> None:
    """Read the mazes to test on (``args.family``, ``args.loaded_maze``; None when not given)
    before the lock makes ``--out``: a refused test leaves no folder and no ``.lock``."""
    if args.mazes is not None and not args.mazes.strip():  # "" tested the run's own maze
        raise UserError(
            "--mazes is empty: give a folder of mazes or random:ROWSxCOLS:..., or leave it out to test on the run's own maze"
        )
    args.family = parse_family(args.mazes) if args.mazes else None
    args.loaded_maze = Maze.load(args.maze) if args.maze and args.family is None else None


def _default_out(target: str, run_dir: Path) -> Path:
    """Where ``test`` writes without ``--out``: the run's own folder, except for a shipped agent,
    whose folder stays as shipped (its tests go under ``saves/runs/tests/``)."""
    if not is_shipped(run_dir):
        return run_dir
    return RUNS_ROOT / "tests" / (target if target in SHIPPED_AGENTS else run_dir.name)


def _test_planner(args, seed: int) -> int:
    """``test PLANNER --maze M`` or ``--mazes SPEC``, into ``args.out``."""
    if args.mazes:
        summary = evaluate_family(
            lambda m: make_planner(args.target, m),
            args.family,
            episodes=args.episodes,
            seed=seed,
            algo=args.target,
            family=args.mazes,
            reward="standard",
        )
        write_test_json(args.out, summary)
        print_summary(summary)
        return 0
    if not args.maze:
        raise UserError(f"test {args.target} needs --maze MAZE (or --mazes SPEC)")
    summary = run_planner_test(args.target, args.maze, args.episodes, seed, args.out)
    print_summary(summary)
    print(f"wrote {printable(Path(args.out) / 'test.json')}")
    return 0


def _test_run(args, loaded, out: Path, seed: int) -> int:
    """``test DIR``: the run's policy on its maze (or ``--maze`` / ``--mazes``), into ``out``."""
    run_dir = loaded.path
    cfg = loaded.config
    mode = getattr(args, "mode", "greedy")
    if args.mazes:
        if cfg.obs != "local":
            raise UserError(
                f"{run_dir}: a '{cfg.obs}' observation run cannot be tested on other mazes; train with --obs local"
            )
        summary = evaluate_family(
            lambda m: loaded.policy(m, mode, seed),
            args.family,
            episodes=args.episodes,
            seed=seed,
            algo=cfg.algo,
            family=args.mazes,
            reward=cfg.reward,
            **cfg.env_options(),
        )
        write_test_json(out, summary)
        print_summary(summary)
        print(f"wrote {printable(out / 'test.json')}")
        return 0
    maze = loaded.maze if args.loaded_maze is None else args.loaded_maze
    policy = loaded.policy(maze, mode, seed)
    result = evaluate(
        policy,
        maze,
        episodes=args.episodes,
        seed=seed,
        algo=cfg.algo,
        reward=cfg.reward,
        **cfg.env_options(),
    )
    if mode != "greedy" and not args.out:
        # the run's own test.json stays its greedy test: another mode goes beside it, in the
        # file a study writes for that mode
        path = out / EXTRA_TEST_FILES[mode]
        write_json(path, result.summary)
    else:
        write_test_json(out, result.summary, result.episodes)
        path = out / "test.json"
    print_summary(result.summary)
    print(f"wrote {printable(path)}")
    return 0
