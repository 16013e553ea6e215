"""``train MAZE --algo NAME --episodes N --seed S --out DIR`` and ``train --resume DIR``."""

from __future__ import annotations

import json
from pathlib import Path

from agents.learning.algorithms import is_dqn, listed
from agents.learning.checkpoint import CHECKPOINT_NAME
from agents.learning.memory import check_training_memory
from agents.runs.folder import read_run_family, read_run_started_from, read_run_testing, read_run_yaml
from agents.runs.interrupts import Interrupted
from agents.runs.jobs import (
    RunSpec,
    run_jobs,
    test_trained_run,
    train_dqn_batch,
    write_run_header,
)
from agents.runs.lock import FolderLock
from agents.runs.start import keep_start, start_again, start_from_run
from app.commands import UserError
from app.commands.common import EpisodeProgress, config_from_args, default_run_dir
from infra.names import printable
from sim.families import parse_family
from sim.maze import Maze


def _print_result(out: Path, summary) -> None:
    train = json.loads((out / "train.json").read_text())
    print(f"run written to {printable(out)}")
    print(
        f"train: {train['episodes']} episodes, goal rate {100 * train['goal_rate']:.1f}%, {train['env_steps']} steps, {train['wall_seconds']:.1f} s"
    )
    if summary:
        ratio = summary["path_ratio_mean"]
        print(
            f"test: {summary['episodes']} episodes, goal rate {100 * summary['goal_rate']:.1f}%, "
            f"steps {summary['steps_mean']:.1f}, path ratio {'-' if ratio is None else f'{ratio:.2f}'}"
        )


def _train(spec: RunSpec, progress: EpisodeProgress, resume: bool, every: int):
    """Train one run; DQN-family runs checkpoint to ``DIR/checkpoint/``."""
    if not is_dqn(spec.config.algo):
        return run_jobs([spec], progress)[0]
    try:
        return train_dqn_batch(
            [spec],
            progress,
            checkpoint_dir=spec.out_dir / "checkpoint",
            checkpoint_every=every,
            resume=resume,
        )[0]
    except KeyboardInterrupt:
        progress.close()  # the bar's last line first, then the one line of the interrupt
        raise


#: what a run writes besides run.yaml, ``train.json`` (the "trained" mark) first: ``--restart`` removes them
RUN_OUTPUTS = (
    "train.json",
    "test.json",
    "test_episodes.json",
    "test_sampled.json",
    "model.pt",
    "metrics.csv",
    "eval.csv",
    "plots/learning.png",
    "carry.pt",
)


def _clear_outputs(out: Path) -> None:
    """Remove a run's results and checkpoint, keeping its ``run.yaml`` (``--restart``); a link
    among them is refused, never followed (``infra.confine``)."""
    from infra.confine import remove_file, remove_tree

    for name in RUN_OUTPUTS:
        remove_file(out / name)
    remove_tree(out / "checkpoint")


def _resume_spec(
    out: Path, test_episodes: int, eval_every: int = 0, eval_episodes: int = 10, restart: bool = False
) -> RunSpec:
    """The spec of the run in ``out`` as its ``run.yaml`` describes it."""
    config, maze, seed = read_run_yaml(out)
    family_spec = read_run_family(out)
    if not is_dqn(config.algo) and not restart:
        raise UserError(
            f"{printable(out)}: a {config.algo} run cannot continue where it stopped (only "
            f"{listed('dqn')} runs keep checkpoints); train it again from the start with: "
            f"python main.py train --resume {printable(out)} --restart"
        )
    family = parse_family(family_spec) if family_spec else None
    spec = RunSpec(
        maze=maze,
        config=config,
        seed=seed,
        out_dir=out,
        test_episodes=0 if family else test_episodes,
        family=family,
        family_spec=family_spec,
        eval_every=eval_every,
        eval_episodes=eval_episodes,
    )
    source = read_run_started_from(out)
    if source:  # a checkpoint holds the carried state; without one, ``start_again`` loads the kept start
        spec.started_from, spec.keep_carry = source, True
    return spec


def _has_test(out: Path) -> bool:
    """True when ``out/test.json`` is a readable test summary."""
    from agents.runs.evaluate import RESULT_KEYS
    from infra.fileio import read_input_bytes

    try:
        data = json.loads(read_input_bytes(out / "test.json"))
    except (OSError, ValueError):
        return False
    return isinstance(data, dict) and all(key in data for key in RESULT_KEYS)


def _finish_test(out: Path, spec: RunSpec) -> int:
    """A run trained but stopped during its test: run the test now, as many episodes as
    ``train.json`` says were asked for, with the run's seed."""
    from agents.runs.folder import load_run
    from infra.fileio import read_input_bytes

    try:
        asked = json.loads(read_input_bytes(out / "train.json")).get("test_episodes", 0)
    except (OSError, ValueError, AttributeError):
        asked = 0
    if not isinstance(asked, int) or asked <= 0 or _has_test(out):
        raise UserError(f"{out}: this run has already finished; nothing to resume")
    spec.test_episodes = asked
    loaded = load_run(out)
    summary = test_trained_run(spec, loaded.policy(spec.maze))
    _print_result(out, summary)
    return 0


#: how a new run is tested unless the command line says otherwise (``RunSpec.testing``'s keys)
TESTING_DEFAULTS = {"test_episodes": 100, "eval_every": 50, "eval_episodes": 10}


def _testing_options(args) -> None:
    """Fill in the test options the command line left out: a resumed (or restarted) run's
    from its ``run.yaml``, so it is tested as the command that started it asked (a resume
    tested 100 episodes where 5 were asked, and put evaluations every 50 episodes after ones
    every 10), else the defaults."""
    recorded = read_run_testing(Path(args.resume)) if args.resume else {}
    for key, default in TESTING_DEFAULTS.items():
        if getattr(args, key, None) is None:
            setattr(args, key, recorded.get(key, default))


def _refuse_run_settings(args) -> None:
    """``--resume DIR`` trains the run as its ``run.yaml`` says: a maze or a setting given with
    it is refused, not ignored (``--set episodes=5`` trained the 300 episodes of run.yaml)."""
    given = [
        flag
        for flag, value in (
            ("MAZE", args.maze),
            ("--mazes", args.mazes),
            ("--algo", args.algo),
            ("--episodes", args.episodes),
            ("--seed", args.seed),
            ("--config", args.config),
            ("--set", args.set or None),
            ("--obs", args.obs),
            ("--init-from", args.init_from),
        )
        if value is not None
    ]
    if given:
        raise UserError(
            f"--resume DIR trains the run as its run.yaml says; {', '.join(given)} would be ignored: "
            "leave it out, train a new run with another --out, or edit run.yaml and train it again "
            "with --resume DIR --restart"
        )


def run(args) -> int:
    """Train one run on one maze with a progress bar, then test it and print the summary."""
    if args.resume:
        _refuse_run_settings(args)
        read_run_yaml(Path(args.resume))  # not a run: refused before the lock leaves a .lock in it
    elif args.seed is None:
        args.seed = 0
    _testing_options(args)
    if args.test_episodes < 0:
        raise UserError("--test-episodes must be 0 or more")
    if args.checkpoint_every < 1:
        raise UserError("--checkpoint-every must be at least 1")
    if args.eval_every < 0 or not 1 <= args.eval_episodes <= 1000:
        raise UserError("--eval-every must be 0 (off) or more, --eval-episodes between 1 and 1000")
    resume = False
    restart = getattr(args, "restart", False)
    if restart and not args.resume:
        raise UserError("--restart goes with --resume DIR: it trains the run in DIR again from episode 0")
    if args.resume:
        out = Path(args.resume)
    else:
        family = None
        if args.mazes:
            if args.maze:
                raise UserError("give either a maze file or --mazes SPEC, not both")
            family = parse_family(args.mazes)
            if args.obs is None:
                args.obs = "local"  # a family needs the maze-independent observation
        elif not args.maze:
            raise UserError(
                "train needs a maze file (python main.py train MAZE --algo ddqna) or --mazes SPEC"
            )
        maze = family[0] if family else Maze.load(args.maze)
        config = config_from_args(args)
        if family and not is_dqn(config.algo):
            raise UserError(f"--mazes trains {listed('dqn')}, not {config.algo}")
        if family and config.obs != "local":
            raise UserError("--mazes needs --obs local: position observations tie a policy to one maze")
        check_training_memory([config], shapes=[maze.shape])
        out = (
            Path(args.out)
            if args.out
            else default_run_dir("family" if family else maze.name, config.algo, args.seed)
        )
        # A family run tests on its own mazes only if asked: generalisation is `test --mazes`.
        spec = RunSpec(
            maze=maze,
            config=config,
            seed=args.seed,
            out_dir=out,
            test_episodes=0 if family else args.test_episodes,
            family=family,
            family_spec=args.mazes,
            eval_every=args.eval_every,
            eval_episodes=args.eval_episodes,
        )
        if not args.init_from and not family and getattr(args, "preset", None):
            from agents.runs.shipped import preset_start, start_of

            start = preset_start(args.preset)  # the classroom agent starts from the seeing agent
            args.init_from = str(start) if start is not None and start_of(config) == start else None
        if args.init_from:
            if family:
                raise UserError("--init-from starts one maze's run from another's; it does not take --mazes")
            start_from_run(spec, Path(args.init_from))
    with FolderLock(out):  # before looking inside: a second process on this folder is refused here
        if args.resume and restart:
            spec = _resume_spec(out, args.test_episodes, args.eval_every, args.eval_episodes, restart=True)
            check_training_memory([spec.config], shapes=[spec.maze.shape])
            if spec.started_from:  # from the very start it began from, kept in DIR/start/
                start_again(spec, out)
            _clear_outputs(out)
            # its fingerprint and testing as this part trains them, should it be stopped again
            write_run_header(spec)
            print(f"{printable(out)}: training again from episode 0 with its run.yaml")
        elif args.resume:
            spec = _resume_spec(out, args.test_episodes, args.eval_every, args.eval_episodes)
            check_training_memory([spec.config], shapes=[spec.maze.shape])
            if (out / "train.json").is_file() and (out / "model.pt").is_file():
                return _finish_test(out, spec)
            resume = (out / "checkpoint" / CHECKPOINT_NAME).exists()
            if not resume and spec.started_from:
                start_again(spec, out)
            if not resume:  # stopped before its first checkpoint: start over, as its run.yaml says
                print(f"{printable(out)}: no checkpoint yet; training again from episode 0 with its run.yaml")
        else:
            if (out / "run.yaml").exists():
                raise UserError(
                    f"{printable(out)}: already holds a run; choose another --out, continue it with "
                    f"--resume {printable(out)}, or train it again from the start with --resume {printable(out)} --restart"
                )
            if args.init_from:  # the start's copy first: run.yaml marks the run as there
                keep_start(spec, Path(args.init_from), out)
            write_run_header(spec)
        progress = EpisodeProgress(
            spec.config.episodes, f"{spec.config.algo} {printable(spec.maze.name)}", disable=args.quiet
        )
        try:
            summary = _train(spec, progress, resume, args.checkpoint_every)
        except Interrupted as exc:
            if "--resume" in str(exc):
                raise
            if not (out / "run.yaml").is_file():
                raise Interrupted(f"{exc}; nothing was trained yet: run the same command again") from None
            if not is_dqn(spec.config.algo):  # SB3 runs keep no checkpoint: they start over
                raise Interrupted(
                    f"{exc}; train it again from the start with: python main.py train --resume {out} --restart"
                ) from None
            # stopped while writing or testing: whatever is on disk is whole, and --resume finishes it
            raise Interrupted(f"{exc}; continue with: python main.py train --resume {out}") from None
        finally:
            progress.close()
        _print_result(out, summary)
    return 0
