"""Train-then-test jobs shared by the ``train`` command, the demo and the experiment runner.

``run_jobs`` takes run specs, packs the DQN-family ones into one stacked ``Trainer`` (they
must share network settings: see ``agents.learning.ddqn.SHARED_SETTINGS``), trains the SB3 baselines
one by one, writes every run folder and then tests each run, writing ``test.json``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

from agents.learning.algorithms import is_dqn
from agents.learning.carry import save_carry
from agents.learning.checkpoint import CHECKPOINT_NAME, load_checkpoint
from agents.learning.config import TEST_EPISODES, AgentConfig
from agents.learning.periodic_eval import PeriodicEvaluator, read_eval_csv
from agents.learning.policy import QPolicy
from agents.learning.trainer import Trainer
from agents.runs.evaluate import check_test_size, evaluate, write_test_json
from agents.runs.folder import load_run_carry, run_fingerprint, write_json, write_run, write_run_yaml
from agents.runs.hooks import (
    CheckpointHook,
    EvaluationHook,
    InterruptHook,
    ProgressHook,
    RunClock,
    evaluator_for,
    run_loop,
)
from sim.maze import Maze

#: The tests beside the greedy ``test.json``, by mode: the SB3 baselines' sampled actions
#: (SB3's ``predict`` default; always run for them) and a DQN-family network's test with its
#: training dropout left on (when the spec asks for it).
EXTRA_TEST_FILES = {"sampled": "test_sampled.json", "dropout": "test_dropout.json"}
SAMPLED_TEST_NAME = EXTRA_TEST_FILES["sampled"]


@dataclass
class RunSpec:
    """One run to train and test: maze, settings, seed and where to write it."""

    maze: Maze
    config: AgentConfig
    seed: int
    out_dir: Path
    test_episodes: int = TEST_EPISODES
    """Test episodes after training (0 skips the test); tested with seed ``seed``."""
    family: list[Maze] | None = None
    """Multi-maze training: every episode draws its maze from here."""
    family_spec: str | None = None
    """The spec the family came from (saved in ``run.yaml``)."""
    eval_every: int = 0
    """Greedy test episodes every this many training episodes, to ``eval.csv`` (0: none)."""
    eval_episodes: int = 10
    """Test episodes of each periodic evaluation."""
    start: Any = None
    """The sequential protocol: what the run starts from (a DQN-family ``Carry``, or an SB3
    model to continue); None starts from scratch."""
    started_from: str | None = None
    """The name of the run ``start`` came from (recorded in ``run.yaml``)."""
    keep_carry: bool = False
    """Write ``carry.pt`` (what this run hands on) beside its weights."""
    start_sha256: str | None = None
    """The sha256 of the file ``start`` was read from (a study's carried start): part of the
    identity its checkpoints record, as two stages of one maze and seed differ in nothing else."""
    test_modes: tuple[str, ...] = ()
    """Tests after the greedy one, each to its ``EXTRA_TEST_FILES`` file: ``dropout`` for a
    DQN-family run trained with dropout (the SB3 baselines' ``sampled`` test always runs)."""

    def __post_init__(self) -> None:
        if self.test_episodes > 0:  # refuse an oversized test before training, not after
            check_test_size(self.test_episodes, self.config.max_steps)

    def testing(self) -> dict[str, int]:
        """How the run is tested (``run.yaml``'s ``testing``): a resumed run goes on with these."""
        return {
            "test_episodes": int(self.test_episodes),
            "eval_every": int(self.eval_every),
            "eval_episodes": int(self.eval_episodes),
        }


ProgressFn = Callable[[int, dict[str, Any]], None]
"""``progress(spec_index, episode_record)`` after every training episode."""


def test_trained_run(
    spec: RunSpec, policy, extra_policies: dict[str, Any] | None = None
) -> dict[str, Any] | None:
    """Run the spec's test episodes with ``policy`` and write ``test.json``; returns the summary.

    ``extra_policies`` (mode -> policy; ``sampled`` for the SB3 baselines, ``dropout`` for a
    DQN-family run): the same test in that mode, written first to its ``EXTRA_TEST_FILES`` file
    and returned inside the summary under the mode's name.
    """
    if spec.test_episodes <= 0:
        return None
    options = {
        "episodes": spec.test_episodes,
        "seed": spec.seed,
        "algo": spec.config.algo,
        "options": spec.config.env(),
    }
    extra = {}
    for mode, extra_policy in (extra_policies or {}).items():
        extra[mode] = evaluate(extra_policy, spec.maze, record_paths=False, **options).summary
        write_json(spec.out_dir / EXTRA_TEST_FILES[mode], extra[mode])
    result = evaluate(policy, spec.maze, **options)
    write_test_json(spec.out_dir, result.summary, result.episodes)
    return {**result.summary, **extra}


def dqn_extra_policies(spec: RunSpec, weights) -> dict[str, Any]:
    """The extra test policies a DQN-family spec asks for: ``dropout`` when its network was
    trained with dropout (without, that test would be the greedy one again)."""
    if "dropout" in spec.test_modes and spec.config.dropout > 0:
        return {"dropout": QPolicy.for_config(weights, spec.config, mode="dropout", seed=spec.seed)}
    return {}


def write_run_header(spec: RunSpec) -> None:
    """Write ``run.yaml`` before training starts, so ``train --resume DIR`` knows the run."""
    write_run_yaml(
        spec.out_dir,
        maze=spec.maze,
        config=spec.config,
        seed=spec.seed,
        family=spec.family_spec,
        started_from=spec.started_from,
        testing=spec.testing(),
    )


def trainer_for(specs: list[RunSpec]) -> Trainer:
    """A fresh stacked trainer for these runs (their mazes, settings, seeds, families and starts)."""
    return Trainer(
        [s.maze for s in specs],
        [s.config for s in specs],
        [s.seed for s in specs],
        families=[s.family for s in specs],
        starts=[s.start for s in specs],
        keep_carries=any(s.keep_carry for s in specs),
    )


def checkpoint_fingerprints(specs: list[RunSpec]) -> list[str]:
    """What a checkpoint of these runs records as theirs: each run's fingerprint (maze,
    settings, seed), with the sha256 of its carried start when it has one."""
    fingerprints = []
    for s in specs:
        fingerprint = run_fingerprint(s.maze, s.config, s.seed, s.family_spec or None)
        fingerprints.append(f"{fingerprint}+start={s.start_sha256}" if s.start_sha256 else fingerprint)
    return fingerprints


def train_dqn_batch(
    specs: list[RunSpec],
    progress: ProgressFn | None = None,
    *,
    checkpoint_dir: Path | None = None,
    checkpoint_every: int = 100,
    resume: bool = False,
) -> list[dict[str, Any] | None]:
    """Train K DQN-family runs in one stacked trainer, write their folders, test them.

    With ``checkpoint_dir``, a checkpoint is written every ``checkpoint_every`` episodes (of
    any run) and on Ctrl+C; ``resume`` continues from the checkpoint there. What the loop does
    beside training is its episode hooks (``agents.runs.hooks``): progress, periodic
    evaluation, checkpoints, the clock and interrupts.
    """
    trainer = trainer_for(specs)
    fingerprints = checkpoint_fingerprints(specs)
    clock = _start_clock(trainer, fingerprints, checkpoint_dir, resume)
    evaluation = EvaluationHook(_evaluators(specs, resume))
    checkpoint = None
    if checkpoint_dir is not None:
        checkpoint = CheckpointHook(
            checkpoint_dir,
            checkpoint_every,
            fingerprints,
            clock,
            run_dir=specs[0].out_dir if len(specs) == 1 else None,
            evaluation=evaluation,
        )
    hooks = [InterruptHook(checkpoint)] + ([ProgressHook(progress)] if progress is not None else [])
    run_loop(trainer, [*hooks, evaluation, *([checkpoint] if checkpoint else []), clock])
    summaries = []
    for k, spec in enumerate(specs):
        stats = _dqn_train_stats(trainer.runs[k], clock.wall(k), len(specs), resume, spec)
        weights = trainer.weights(k)
        try:
            _write_dqn_run(trainer, k, spec, weights, stats, evaluation.rows(k))
        except OSError as exc:
            if checkpoint is None:
                raise
            raise checkpoint.keep_after_write_error(exc, trainer, spec.out_dir) from None
        policy = QPolicy.for_config(weights, spec.config)
        summaries.append(test_trained_run(spec, policy, dqn_extra_policies(spec, weights)))
    return summaries


def _start_clock(
    trainer: Trainer, fingerprints: list[str], checkpoint_dir: Path | None, resume: bool
) -> RunClock:
    """The runs' clock; ``resume`` continues the trainer from the checkpoint in
    ``checkpoint_dir``, and the clock from the seconds it records (a resumed run's
    ``train.json`` counts every part)."""
    if not resume:
        return RunClock([0.0] * len(trainer.runs))
    if checkpoint_dir is None:
        raise ValueError("resume needs a checkpoint_dir")
    before = load_checkpoint(trainer, checkpoint_dir, fingerprints)
    return RunClock(before, {k: before[k] for k, state in enumerate(trainer.runs) if state.finished})


def _evaluators(specs: list[RunSpec], resume: bool) -> dict[int, PeriodicEvaluator]:
    """The periodic evaluation of each spec that asks for one; a resumed run's goes on from
    its ``eval.csv``."""
    evaluators = {}
    for k, s in enumerate(specs):
        evaluator = evaluator_for(s.maze, s.config, s.seed, s.eval_every, s.eval_episodes, s.family)
        if evaluator is not None:
            evaluators[k] = evaluator
    if resume:
        for k, evaluator in evaluators.items():
            evaluator.rows = read_eval_csv(specs[k].out_dir)
    return evaluators


def _dqn_train_stats(state, seconds: float, batched: int, resume: bool, spec: RunSpec) -> dict[str, Any]:
    """``train.json`` of one run of a stacked batch."""
    return {
        "env_steps": state.env_steps,
        "updates": state.updates,
        "wall_seconds": seconds,
        "steps_per_second": state.env_steps / seconds if seconds > 0 else 0.0,
        "batched_runs": batched,
        "resumed": resume,
        "test_episodes": spec.test_episodes,
    }


def _write_dqn_run(trainer: Trainer, k: int, spec: RunSpec, weights, stats: dict, rows) -> None:
    """Write run ``k``'s folder (and ``carry.pt`` when the spec hands its state on)."""
    state = trainer.runs[k]
    write_run(
        spec.out_dir,
        maze=spec.maze,
        config=spec.config,
        seed=spec.seed,
        weights=weights,
        history=state.history,
        train_stats=stats,
        family=spec.family_spec,
        evaluation=rows,
        started_from=spec.started_from,
        testing=spec.testing(),
    )
    if spec.keep_carry:
        carry = trainer.carry(k)
        carry.source = spec.out_dir.name
        save_carry(spec.out_dir, carry)


def train_sb3_run(spec: RunSpec, progress: ProgressFn | None = None, index: int = 0) -> dict[str, Any] | None:
    """Train one PPO / A2C run, write its folder, test it."""
    # stable-baselines3: only when an SB3 run trains (a DQN study never loads it)
    from agents.baselines.sb3 import Sb3Policy, policy_state, save_sb3_carry, train_sb3

    cfg = spec.config
    result = train_sb3(
        cfg.algo,
        spec.maze,
        episodes=cfg.episodes,
        seed=spec.seed,
        options=cfg.env(),
        progress=(lambda rec: progress(index, rec)) if progress else None,
        start=spec.start,
        carry_optimizer=cfg.carry_optimizer,
    )
    history = [{**rec, "epsilon": None, "loss_mean": None, "astar_share": 0.0} for rec in result.episodes]
    for i, rec in enumerate(history):
        rec["episode"] = i
    stats = {
        "env_steps": result.env_steps,
        "updates": result.updates,
        "wall_seconds": result.wall_seconds,
        "steps_per_second": result.env_steps / result.wall_seconds if result.wall_seconds > 0 else 0.0,
        "n_envs": result.n_envs,
        "test_episodes": spec.test_episodes,
    }
    write_run(
        spec.out_dir,
        maze=spec.maze,
        config=cfg,
        seed=spec.seed,
        weights=policy_state(result.model),
        history=history,
        train_stats=stats,
        started_from=spec.started_from,
        testing=spec.testing(),
    )
    if spec.keep_carry:
        save_sb3_carry(spec.out_dir, result.model)
    return test_trained_run(
        spec,
        Sb3Policy(result.model),
        {"sampled": Sb3Policy(result.model, deterministic=False, seed=spec.seed)},
    )


def run_jobs(
    specs: list[RunSpec],
    progress: ProgressFn | None = None,
    *,
    checkpoint_dir: Path | None = None,
    checkpoint_every: int = 100,
) -> list[dict[str, Any] | None]:
    """Train and test every spec; DQN-family specs share one stacked trainer, which with
    ``checkpoint_dir`` keeps a checkpoint there (every ``checkpoint_every`` episodes and when
    stopped) and continues from one it finds."""
    dqn = [i for i, s in enumerate(specs) if is_dqn(s.config.algo)]
    out: list[dict[str, Any] | None] = [None] * len(specs)
    if dqn:
        batch_progress = (lambda k, rec: progress(dqn[k], rec)) if progress else None
        resume = checkpoint_dir is not None and (checkpoint_dir / CHECKPOINT_NAME).is_file()
        batch = train_dqn_batch(
            [specs[i] for i in dqn],
            batch_progress,
            checkpoint_dir=checkpoint_dir,
            checkpoint_every=checkpoint_every,
            resume=resume,
        )
        for i, summary in zip(dqn, batch):
            out[i] = summary
    for i, spec in enumerate(specs):
        if not is_dqn(spec.config.algo):
            out[i] = train_sb3_run(spec, progress, i)
    return out


def start_from_folder(spec: RunSpec, folder: Path, name: str) -> None:
    """``spec`` starts from what the run files in ``folder`` hand on (a DQN ``Carry`` or an SB3
    carry, from ``carry.pt`` or ``model.pt``); ``name`` is recorded as where it started."""
    if is_dqn(spec.config.algo):
        spec.start = load_run_carry(folder)
    else:
        from agents.baselines.sb3 import load_sb3_carry  # stable-baselines3: SB3 runs only

        spec.start = load_sb3_carry(folder)
    spec.started_from = name
