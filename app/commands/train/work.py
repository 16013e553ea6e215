"""``train MAZE --algo NAME --episodes N --seed S --out DIR`` and ``train --resume DIR``.

``run`` checks the options, lets one builder plan the run (a new one on a maze, from scratch
or ``--init-from`` another run; a new one on a maze family; ``--resume``; ``--restart``) and
executes the plan: train, test, print the summary.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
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
from app.commands.train import TESTING_DEFAULTS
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


def _train_json_count(out: Path, key: str) -> int | None:
    """The whole number ``out/train.json`` records under ``key``; None when it records none."""
    from infra.fileio import read_input_bytes

    try:
        value = json.loads(read_input_bytes(out / "train.json")).get(key)
    except (OSError, ValueError, AttributeError):
        return None
    return value if isinstance(value, int) and not isinstance(value, bool) else None


def _finish_test(out: Path, spec: RunSpec) -> int:
    """A run trained but stopped during its test: run the test now, as many episodes as
    ``train.json`` says were asked for, with the run's seed."""
    from agents.runs.folder import load_run

    asked = _train_json_count(out, "test_episodes") or 0
    if asked <= 0 or _has_test(out):
        raise UserError(f"{out}: this run has already finished; nothing to resume")
    spec.test_episodes = asked
    loaded = load_run(out)
    summary = test_trained_run(spec, loaded.policy(spec.maze))
    _print_result(out, summary)
    return 0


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


@dataclass
class Plan:
    """What one ``train`` command does: the run to train, whether it continues from the
    checkpoint in ``DIR/checkpoint/``, and for a new run the folder it starts from."""

    spec: RunSpec
    resume: bool = False
    init_from: Path | None = None
    """A new run's ``--init-from`` (or its preset's start): copied into ``DIR/start/`` first."""
    test_only: bool = False
    """The run trained but stopped during its test: only the test is left to run."""


def run(args) -> int:
    """Train one run on one maze with a progress bar, then test it and print the summary."""
    _check_options(args)
    if args.resume:
        out = Path(args.resume)
        with FolderLock(out):  # before looking inside: a second process on this folder is refused here
            plan = _restart_plan(args, out) if getattr(args, "restart", False) else _resume_plan(args, out)
            return _finish_test(out, plan.spec) if plan.test_only else _execute(args, plan)
    plan = _family_plan(args) if args.mazes else _maze_plan(args)
    with FolderLock(plan.spec.out_dir):
        _begin_new_run(plan)
        return _execute(args, plan)


def _check_options(args) -> None:
    """The refusals every kind of run shares, before anything is read or written: settings
    given with ``--resume``, a folder that holds no run, the test and checkpoint options,
    ``--restart`` without ``--resume``. Fills in the seed and the test options left out."""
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
    if getattr(args, "restart", False) and not args.resume:
        raise UserError("--restart goes with --resume DIR: it trains the run in DIR again from episode 0")


def _new_spec(args, maze: Maze, config, family: list[Maze] | None = None) -> RunSpec:
    """A new run's spec: in ``--out``, else in a fresh folder under ``saves/runs/``."""
    out = (
        Path(args.out)
        if args.out
        else default_run_dir("family" if family else maze.name, config.algo, args.seed)
    )
    # A family run tests on its own mazes only if asked: generalisation is `test --mazes`.
    return RunSpec(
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


def _family_plan(args) -> Plan:
    """``--mazes SPEC``: a new DQN-family run on a maze family, from scratch."""
    if args.maze:
        raise UserError("give either a maze file or --mazes SPEC, not both")
    family = parse_family(args.mazes)
    if args.obs is None:
        args.obs = "local"  # a family needs the maze-independent observation
    config = config_from_args(args)
    if not is_dqn(config.algo):
        raise UserError(f"--mazes trains {listed('dqn')}, not {config.algo}")
    if config.obs != "local":
        raise UserError("--mazes needs --obs local: position observations tie a policy to one maze")
    check_training_memory([config], shapes=[family[0].shape])
    spec = _new_spec(args, family[0], config, family)
    if args.init_from:
        raise UserError("--init-from starts one maze's run from another's; it does not take --mazes")
    return Plan(spec)


def _maze_plan(args) -> Plan:
    """``MAZE``: a new run on one maze, from scratch or, with ``--init-from`` (or a preset that
    starts from a shipped agent), from another run."""
    if not args.maze:
        raise UserError("train needs a maze file (python main.py train MAZE --algo ddqna) or --mazes SPEC")
    maze = Maze.load(args.maze)
    config = config_from_args(args)
    check_training_memory([config], shapes=[maze.shape])
    spec = _new_spec(args, maze, config)
    start = args.init_from or _preset_start(args, config)
    return _init_from_plan(spec, Path(start)) if start else Plan(spec)


def _preset_start(args, config) -> str | None:
    """The shipped run a ``--preset`` starts from (the classroom agent starts from the seeing
    agent), when these settings are still that preset's; else None."""
    if not getattr(args, "preset", None):
        return None
    from agents.runs.shipped import preset_start, start_of

    start = preset_start(args.preset)
    return str(start) if start is not None and start_of(config) == start else None


def _init_from_plan(spec: RunSpec, source: Path) -> Plan:
    """The paper's sequential protocol: ``spec`` starts from the run in ``source`` (checked
    here, before the run's folder is made)."""
    start_from_run(spec, source)
    return Plan(spec, init_from=source)


def _begin_new_run(plan: Plan) -> None:
    """Inside the new run's folder lock: refuse a folder that holds a run, keep the copy of the
    start, write ``run.yaml``."""
    out = plan.spec.out_dir
    if (out / "run.yaml").exists():
        raise UserError(
            f"{printable(out)}: already holds a run; choose another --out, continue it with "
            f"--resume {printable(out)}, or train it again from the start with --resume {printable(out)} --restart"
        )
    if plan.init_from:  # the start's copy first: run.yaml marks the run as there
        keep_start(plan.spec, plan.init_from, out)
    write_run_header(plan.spec)


def _resume_plan(args, out: Path) -> Plan:
    """``--resume DIR``: continue the run in ``out`` from its checkpoint; without one, train it
    again from episode 0 as its ``run.yaml`` says; a run that trained but was stopped during
    its test has only its test left."""
    spec = _resume_spec(out, args.test_episodes, args.eval_every, args.eval_episodes)
    check_training_memory([spec.config], shapes=[spec.maze.shape])
    checkpoint = (out / "checkpoint" / CHECKPOINT_NAME).exists()
    if (out / "train.json").is_file() and (out / "model.pt").is_file():
        # the app's autosave writes these mid-training too, beside its checkpoint
        trained = _train_json_count(out, "episodes")
        if not (checkpoint and trained is not None and trained < spec.config.episodes):
            return Plan(spec, test_only=True)
    if checkpoint:
        return Plan(spec, resume=True)
    if spec.started_from:
        start_again(spec, out)
    print(f"{printable(out)}: no checkpoint yet; training again from episode 0 with its run.yaml")
    return Plan(spec)


def _restart_plan(args, out: Path) -> Plan:
    """``--resume DIR --restart``: train the run in ``out`` again from episode 0 with its
    ``run.yaml`` (any algorithm), its results and checkpoint removed first."""
    spec = _resume_spec(out, args.test_episodes, args.eval_every, args.eval_episodes, restart=True)
    check_training_memory([spec.config], shapes=[spec.maze.shape])
    if spec.started_from:  # from the very start it began from, kept in DIR/start/
        start_again(spec, out)
    _clear_outputs(out)
    # its fingerprint and testing as this part trains them, should it be stopped again
    write_run_header(spec)
    print(f"{printable(out)}: training again from episode 0 with its run.yaml")
    return Plan(spec)


def _execute(args, plan: Plan) -> int:
    """Train the planned run with a progress bar, then print its summary; an interrupt says
    in one line how to go on."""
    spec = plan.spec
    progress = EpisodeProgress(
        spec.config.episodes, f"{spec.config.algo} {printable(spec.maze.name)}", disable=args.quiet
    )
    try:
        summary = _train(spec, progress, plan.resume, args.checkpoint_every)
    except Interrupted as exc:
        if "--resume" in str(exc):
            raise
        raise _interrupt_advice(exc, spec) from None
    finally:
        progress.close()
    _print_result(spec.out_dir, summary)
    return 0


def _interrupt_advice(exc: Interrupted, spec: RunSpec) -> Interrupted:
    """The interrupt's line with what to run next."""
    out = spec.out_dir
    if not (out / "run.yaml").is_file():
        return Interrupted(f"{exc}; nothing was trained yet: run the same command again")
    if not is_dqn(spec.config.algo):  # SB3 runs keep no checkpoint: they start over
        return Interrupted(
            f"{exc}; train it again from the start with: python main.py train --resume {out} --restart"
        )
    # stopped while writing or testing: whatever is on disk is whole, and --resume finishes it
    return Interrupted(f"{exc}; continue with: python main.py train --resume {out}")
