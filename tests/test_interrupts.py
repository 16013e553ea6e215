"""Ctrl+C and SIGTERM stop at a step boundary: one line, exit 130, and a resume that ends
exactly where the uninterrupted run ends.

``interrupt_harness.py`` sends a real SIGINT to a process running the real ``main.main``
at random moments (one process, so the imports are paid once); the tests here compare every
resumed run's weights and ``metrics.csv`` with the uninterrupted run. A real ``main.py``
subprocess gets SIGTERM and SIGINT too.
"""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import torch
from inprocess import run_main, start_gated, wait_ready
from test_cli_agents import ENV01, SMALL

import agents.runs.interrupts as interrupts

from conftest import ROOT


def metrics_rows(run: Path) -> list[dict[str, str]]:
    """``metrics.csv`` without the wall-clock column."""
    with open(run / "metrics.csv", newline="") as handle:
        return [{k: v for k, v in row.items() if k != "seconds"} for row in csv.DictReader(handle)]


def same_run(a: Path, b: Path) -> bool:
    """Same weights bit for bit and the same metrics rows."""
    wa, wb = torch.load(a / "model.pt", weights_only=True), torch.load(b / "model.pt", weights_only=True)
    return (
        wa.keys() == wb.keys()
        and all(torch.equal(wa[k], wb[k]) for k in wa)
        and metrics_rows(a) == metrics_rows(b)
    )


def one_line(text: str) -> list[str]:
    """The non-empty lines of ``text``."""
    return [line for line in text.splitlines() if line.strip()]


@pytest.mark.slow
def test_sigint_at_10_random_moments_then_resume_matches_the_uninterrupted_run(tmp_path):
    proc = subprocess.run(
        [sys.executable, str(ROOT / "tests" / "interrupt_harness.py"), str(tmp_path), "10", "16"],
        capture_output=True,
        text=True,
        timeout=600,
        cwd=ROOT,
    )
    assert proc.returncode == 0, proc.stderr
    report = json.loads(proc.stdout)
    straight = tmp_path / "straight"
    inside_training = 0
    for trial in report["trials"]:
        out = Path(trial["out"])
        assert trial["rc1"] in (0, 130), trial
        assert "Traceback" not in trial["err1"] + trial["err2"], trial
        if trial["rc1"] == 130:
            lines = one_line(trial["err1"])
            assert len(lines) == 1 and lines[0].startswith("interrupted (SIGINT)"), trial
            inside_training += "checkpoint saved" in lines[0]
            assert trial["rc2"] == 0, trial
        assert same_run(out, straight), trial
        assert not [p for p in out.rglob("*") if p.name.endswith((".tmp", ".tmp.png"))], trial
    interrupted = sum(t["rc1"] == 130 for t in report["trials"])
    # moments in the first 70 % of the run: nearly every trial is stopped, some inside training
    assert interrupted >= 7 and inside_training >= 2, (interrupted, inside_training)


@pytest.mark.slow
def test_sigterm_to_a_real_train_process_checkpoints_and_resumes_exactly(tmp_path):
    signum = signal.SIGTERM  # SIGINT is the harness's signal above
    args = [
        "--algo",
        "ddqna",
        "--episodes",
        "20",
        "--seed",
        "2",
        "--test-episodes",
        "0",
        "--quiet",
        "--checkpoint-every",
        "7",
        *SMALL,
    ]
    out = tmp_path / "stopped"
    proc = start_gated("checkpoint", "train", ENV01, "--out", str(out), *args)
    try:
        wait_ready(proc)  # the checkpoint at episode 7 is written; training waits at the next step
        proc.send_signal(signum)
        _, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == 130, err
    lines = one_line(err)
    assert len(lines) == 1 and f"interrupted ({signal.Signals(signum).name}) after episode" in lines[0], err
    assert "checkpoint saved" in lines[0] and f"--resume {out}" in lines[0]
    assert not (out / "model.pt").exists()
    assert run_main("train", "--resume", str(out), "--quiet", "--test-episodes", "0").returncode == 0
    straight = tmp_path / "straight"
    assert run_main("train", ENV01, "--out", str(straight), *args).returncode == 0
    assert same_run(out, straight)


def test_deferred_turns_a_signal_into_a_request_and_never_loses_it():
    seen = []
    previous = signal.signal(signal.SIGINT, lambda *_: seen.append("outer"))
    try:
        with pytest.raises(interrupts.Interrupted, match="SIGINT"):
            with interrupts.deferred():
                os.kill(os.getpid(), signal.SIGINT)
                time.sleep(0.05)
                assert interrupts.requested()  # the block went on: only a flag was set
        assert not seen  # the request was raised at the block's end, not passed to the old handler
        assert signal.getsignal(signal.SIGINT) is not interrupts._remember  # the old handler is back
        with interrupts.deferred():
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.05)
            assert (
                interrupts.take() == "SIGINT" and not interrupts.requested()
            )  # taken: nothing raised at the end
    finally:
        signal.signal(signal.SIGINT, previous)


def test_a_signal_inside_training_finishes_the_step(tmp_path, monkeypatch):
    """The fault itself: before, the signal's KeyboardInterrupt left the env one step ahead of
    the trainer's counters. Here SIGINT arrives from inside an env step."""
    from agents.learning.checkpoint import load_checkpoint
    from agents.learning.config import AgentConfig
    from agents.learning.trainer import Trainer
    from agents.runs.jobs import RunSpec, train_dqn_batch
    from sim.env import MazeEnv
    from sim.maze import Maze

    maze = Maze.load(ENV01)
    config = AgentConfig.for_algo("ddqna", episodes=30, hidden=16, batch_size=16, learning_starts=16)
    real_step = MazeEnv.step
    calls = []

    def step(self, action):
        calls.append(1)
        if len(calls) == 40:
            os.kill(os.getpid(), signal.SIGINT)  # delivered inside the step, as Ctrl+C can be
        return real_step(self, action)

    monkeypatch.setattr(MazeEnv, "step", step)
    spec = RunSpec(maze=maze, config=config, seed=5, out_dir=tmp_path / "r", test_episodes=0)
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        with pytest.raises(interrupts.Interrupted, match="checkpoint saved"):
            train_dqn_batch([spec], checkpoint_dir=tmp_path / "r" / "checkpoint")
    finally:
        signal.signal(signal.SIGINT, previous)
    trainer = Trainer.single(maze, config, 5)
    load_checkpoint(trainer, tmp_path / "r" / "checkpoint")
    state = trainer.runs[0]
    assert (
        state.env_steps == 40 and trainer.total_steps == 40
    )  # the step that was hit was finished and counted
    assert state.env.steps == len(state.path) - 1 and not state.env.done  # env and trainer agree
