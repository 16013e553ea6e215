"""Episode hooks: what a training loop does beside ``Trainer.step()`` (Stable-Baselines3's callbacks).

A training loop steps a ``Trainer`` and hands every step's results to its hooks, in their
order: ``before_step`` before each step (an interrupt leaves the loop there, where the state
is whole), ``on_episode_end`` after each finished episode of any run (True asks the loop to
stop), ``on_run_end`` when a run has done its last episode. The ``train`` command's loop
(``run_loop``, used by ``agents.runs.jobs.train_dqn_batch``) runs progress, evaluation,
checkpoint and clock hooks in that order, so a checkpoint holds the evaluation just made; the
app's controller steps frame by frame and hands its results to the same evaluation hook
(``end_of_step``). No hook draws from the trainer's random generators: results are the same
with any set of hooks.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any, Callable, Iterable, Protocol, Sequence

from agents.learning.checkpoint import save_checkpoint
from agents.learning.periodic_eval import PeriodicEvaluator, write_eval_csv
from agents.learning.trainer import StepResult, Trainer
from agents.runs import interrupts
from agents.runs.folder import metrics_csv_text
from infra.confine import WriteRefused
from infra.fileio import atomic_write_text


class EpisodeHook:
    """One thing a training loop does beside training; every method does nothing by default."""

    def before_step(self, trainer: Trainer) -> None:
        """Before every ``Trainer.step()``; may raise to leave the loop (an interrupt)."""

    def on_episode_end(self, trainer: Trainer, result: StepResult) -> bool:
        """After ``result`` ended an episode of its run; True asks the loop to stop."""
        return False

    def on_run_end(self, trainer: Trainer, result: StepResult) -> None:
        """After ``result`` ended its run's last episode (``on_episode_end`` has seen it)."""


def end_of_step(hooks: Sequence[EpisodeHook], trainer: Trainer, results: Iterable[StepResult]) -> bool:
    """Hand one step's results to ``hooks`` in order; True when one of them asked to stop
    (every hook still sees every episode's end)."""
    stop = False
    for result in results:
        if result.episode_done:
            for hook in hooks:
                stop = hook.on_episode_end(trainer, result) or stop
        if result.run_finished:
            for hook in hooks:
                hook.on_run_end(trainer, result)
    return stop


def run_loop(trainer: Trainer, hooks: Sequence[EpisodeHook]) -> None:
    """Step ``trainer`` until every run has finished or a hook asks to stop. Ctrl+C and
    SIGTERM only set a flag in here (``interrupts.deferred``): a step always completes, so a
    checkpoint never holds an env or a replay one step ahead of the trainer's counters."""
    with interrupts.deferred():
        while not trainer.finished:
            for hook in hooks:
                hook.before_step(trainer)
            if end_of_step(hooks, trainer, trainer.step()):
                return


class ProgressHook(EpisodeHook):
    """``progress(run_index, episode_record)`` after every finished episode (a progress bar)."""

    def __init__(self, progress: Callable[[int, dict[str, Any]], None]):
        self.progress = progress

    def on_episode_end(self, trainer: Trainer, result: StepResult) -> bool:
        """Report the episode."""
        self.progress(result.run, result.record)
        return False


class RunClock(EpisodeHook):
    """Each run's training seconds: those of the parts before this one (a resumed run's
    checkpoint records them) plus this part's, which stop counting when the run finishes."""

    def __init__(self, before: Sequence[float], finished: dict[int, float] | None = None):
        self.before = list(before)
        self.finished_at = dict(finished or {})
        self.start = time.perf_counter()

    def wall(self, k: int) -> float:
        """Run ``k``'s training seconds so far."""
        return self.finished_at.get(k, self.before[k] + time.perf_counter() - self.start)

    def walls(self) -> list[float]:
        """Every run's training seconds so far."""
        return [self.wall(k) for k in range(len(self.before))]

    def on_run_end(self, trainer: Trainer, result: StepResult) -> None:
        """The run's time stops here."""
        self.finished_at[result.run] = self.wall(result.run)


def evaluator_for(
    maze, config, seed: int, every: int, episodes: int, family=None
) -> PeriodicEvaluator | None:
    """The periodic greedy evaluation of one run (None when ``every`` is 0: off)."""
    if every <= 0:
        return None
    return PeriodicEvaluator(maze, config, seed, every=every, episodes=episodes, family=family)


class EvaluationHook(EpisodeHook):
    """Every K episodes, greedy test episodes of the runs that have an evaluator (run index ->
    ``PeriodicEvaluator``). The ``train`` command runs each at once; ``background`` (the app)
    only starts it, from a copy of the weights, for the frames to advance a few steps at a
    time, and first finishes the previous one if the frames have not."""

    def __init__(self, evaluators: dict[int, PeriodicEvaluator], background: bool = False):
        self.evaluators = evaluators
        self.background = background

    def rows(self, k: int) -> list[dict[str, Any]] | None:
        """Run ``k``'s evaluations so far (``eval.csv``'s rows), None when it has no evaluator."""
        evaluator = self.evaluators.get(k)
        return evaluator.rows if evaluator is not None else None

    def on_episode_end(self, trainer: Trainer, result: StepResult) -> bool:
        """Evaluate the run when its episode count calls for it."""
        evaluator = self.evaluators.get(result.run)
        done = result.episode + 1
        if evaluator is None or not evaluator.due(done):
            return False
        if not self.background:
            evaluator.run(trainer.weights(result.run), done)
            return False
        while evaluator.running:
            evaluator.advance(10_000)
        evaluator.start(trainer.weights(result.run), done)
        return False


class TrainingClock(Protocol):
    """What a checkpoint reads its runs' training seconds from (``RunClock``, the app's controller)."""

    def walls(self) -> list[float]:
        """Every run's training seconds so far."""


class CheckpointHook(EpisodeHook):
    """A checkpoint in ``folder`` every ``every`` episodes (of any run) while training goes on
    (0: only when asked, as the app's timed autosave does); with ``run_dir`` (a one-run
    trainer) each also writes the finished episodes to its ``metrics.csv`` and its
    evaluations to ``eval.csv``."""

    def __init__(
        self,
        folder: Path,
        every: int,
        fingerprints: list[str],
        clock: TrainingClock,
        *,
        run_dir: Path | None = None,
        evaluation: EvaluationHook | None = None,
    ):
        self.folder = folder
        self.every = int(every)
        self.fingerprints = fingerprints
        self.clock = clock
        self.run_dir = run_dir
        self.evaluation = evaluation

    def save(self, trainer: Trainer) -> None:
        """Write the checkpoint (the trainer with each run's training seconds)."""
        save_checkpoint(trainer, self.folder, fingerprints=self.fingerprints, wall_seconds=self.clock.walls())

    def write(self, trainer: Trainer) -> None:
        """The checkpoint, and a one-run trainer's episodes and evaluations so far."""
        self.save(trainer)
        if self.run_dir is not None:  # keep the finished episodes on disk as we go
            atomic_write_text(self.run_dir / "metrics.csv", metrics_csv_text(trainer.runs[0].history))
            rows = self.evaluation.rows(0) if self.evaluation is not None else None
            if rows is not None:
                write_eval_csv(self.run_dir, rows)

    def on_episode_end(self, trainer: Trainer, result: StepResult) -> bool:
        """Checkpoint every ``every`` episodes, unless training has just finished."""
        if self.every and (result.episode + 1) % self.every == 0 and not trainer.finished:
            self.write(trainer)
        return False

    def keep_after_write_error(self, exc: OSError, trainer: Trainer, out_dir: Path) -> OSError:
        """The error to raise when ``out_dir`` could not be written after training
        (``keep_trained_state``, with this hook's checkpoint)."""
        return keep_trained_state(exc, lambda: self.save(trainer), self.folder, out_dir)


def keep_trained_state(
    exc: OSError, save: Callable[[], None], checkpoint_dir: Path, out_dir: Path
) -> OSError:
    """A run folder that could not be written after training (a full disk): ``save`` the
    finished trainer's checkpoint if there is room, so ``--resume`` writes the files without
    training again; the error returned names the file that failed and says what to do. A write
    the program refuses (a link, a shipped folder: ``infra.confine``) is no disk to make room
    on: it is returned as it is."""
    if isinstance(exc, WriteRefused):
        return exc
    try:
        save()
        kept = f"the trained state is saved in {checkpoint_dir}"
    except OSError:
        kept = "the last checkpoint (if any) is kept"
    # a study's job trains in DIR/jobs/job-N, a scratch folder: the study is what to run again
    again = (
        f"python main.py train --resume {out_dir}"
        if Path(checkpoint_dir).parent == Path(out_dir)
        else "run the same command again"
    )
    hint = f"{exc.strerror or exc}; {kept}: make room, then {again}"
    return OSError(exc.errno, hint, exc.filename)


class InterruptHook(EpisodeHook):
    """Ctrl+C or SIGTERM between two steps: write the checkpoint (when there is one), then
    leave the loop with ``Interrupted`` saying how to continue."""

    def __init__(self, checkpoint: CheckpointHook | None):
        self.checkpoint = checkpoint

    def before_step(self, trainer: Trainer) -> None:
        """Raise ``Interrupted`` when a signal came since the last step."""
        if not interrupts.requested():
            return
        name = interrupts.take()
        checkpoint = self.checkpoint
        if checkpoint is None:
            raise interrupts.Interrupted(f"interrupted ({name})")
        checkpoint.write(trainer)
        done = min(s.episode for s in trainer.runs)
        raise interrupts.Interrupted(
            f"interrupted ({name}) after episode {done}; checkpoint saved. "
            f"Continue with: python main.py train --resume {checkpoint.run_dir}"
            if checkpoint.run_dir is not None
            else f"interrupted ({name}); checkpoint saved in {checkpoint.folder}"
        )
