"""``bench_gui()``: the train scene's frames and its training speed at max speed, measured headless
(``bench --only gui``).

Two parts, each with its baseline timed in the same process:

* frames: the real ``Game`` loop with the train scene on ``saves/mazes/paper/env-11-k3.yaml``,
  every overlay on (A* path, Q heatmap, trail) at the fastest speed, each frame timed;
* max speed: the app's default agent (the classroom preset, from the shipped seeing agent) on the
  painted comb (``saves/mazes/classroom-crossing/comb.yaml``) at max speed in the real loop (the
  60 Hz clock included), against the bare ``Trainer.step()`` loop with the same settings, start
  and periodic greedy tests, as the ``train`` command runs it. The two alternate in blocks, so a
  change in the machine's load hits both alike, and the headless loop takes exactly the steps the
  app took in the block before (the same episodes: same seed, settings and start;
  ``max_speed.same_episodes`` checks it), so a stretch of costly steps weighs on both alike;
  ``max_speed.ratio`` is the app's share of the headless rate (target >= 0.8).
"""

from __future__ import annotations

import os
import time

import numpy as np

BENCH_MAZE = "saves/mazes/paper/env-11-k3.yaml"
MAX_SPEED_MAZE = "saves/mazes/classroom-crossing/comb.yaml"
WARMUP_STEPS = 200
#: Episodes of the benchmark runs: more than they can train, so none finishes while timed.
MAX_SPEED_EPISODES = 100_000


def headless_steps_per_second(maze, config, seed: int, seconds: float, warmup: int = WARMUP_STEPS) -> float:
    """Steps per second of the bare trainer loop after ``warmup`` steps (as the ``train`` command
    runs it)."""
    from agents.learning.trainer import Trainer

    trainer = Trainer.single(maze, config, seed)
    for _ in range(warmup):
        trainer.step()
    n, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds and not trainer.finished:
        trainer.step()
        n += 1
    return n / (time.perf_counter() - start)


def _dummy_drivers() -> None:
    os.environ["SDL_VIDEODRIVER"] = "dummy"
    os.environ["SDL_AUDIODRIVER"] = "dummy"
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
    import torch

    torch.set_num_threads(1)


def bench_gui(frames: int = 600, max_speed_seconds: float | None = None, warmup: int = WARMUP_STEPS) -> dict:
    """p50 / p95 frame time (ms) and training steps/s of the train scene, the headless steps/s,
    and ``max_speed`` (``bench_max_speed``; its blocks last ``max_speed_seconds``, by default
    one per 100 frames). Each trainer first takes ``warmup`` steps (fewer: a quicker, rougher
    figure, as the tests want)."""
    _dummy_drivers()
    from app import data_root
    from app.core.game import Game
    from app.scenes.train import SPEEDS, TrainScene
    from sim.maze import Maze

    maze = Maze.load(data_root() / BENCH_MAZE)
    game = Game(size=(1280, 800), seed=0)
    scene = TrainScene(game, maze, algo="ddqna", seed=0, episodes=MAX_SPEED_EPISODES)
    game.push(scene)
    game.apply_pending()
    scene.show_astar = scene.show_q = scene.show_trail = True
    for _ in range(warmup):
        scene.step_once()
    scene.set_speed(len(SPEEDS) - 1)
    scene.playing = True
    game.run_frames(10)  # first frames build caches
    times = []
    steps0 = scene.run.env_steps
    start = last = time.perf_counter()
    for _ in range(frames):
        game.tick(max(time.perf_counter() - last, 1e-4))
        now = time.perf_counter()
        times.append((now - last) * 1000.0)
        last = now
    elapsed = time.perf_counter() - start
    gui_steps = scene.run.env_steps - steps0
    config = scene.config
    game.shutdown()
    seconds = max_speed_seconds if max_speed_seconds is not None else max(1.0, frames / 100)
    headless = headless_steps_per_second(
        maze, config, 0, max(min(2.0, 2 * seconds), min(elapsed, 6.0)), warmup
    )
    return {
        "frame_ms_p50": float(np.percentile(times, 50)),
        "frame_ms_p95": float(np.percentile(times, 95)),
        "train_steps_per_second": gui_steps / elapsed if elapsed > 0 else 0.0,
        "headless_steps_per_second": headless,
        "max_speed": bench_max_speed(seconds, warmup=warmup),
    }


def bench_max_speed(seconds: float = 6.0, rounds: int = 3, warmup: int = WARMUP_STEPS) -> dict:
    """The app's training at max speed against the ``train`` command's loop, on the same maze
    (the comb) with the same settings (the app's default) and start, in ``rounds`` alternating
    blocks of ``seconds`` each, over the same steps: env steps/s of both, their ratio, the frames
    drawn a second, and whether both trained the same episodes."""
    _dummy_drivers()
    from agents.learning.periodic_eval import PeriodicEvaluator
    from agents.runs.shipped import start_of
    from app import data_root
    from app.core.game import FPS, Game
    from app.scenes.train import SPEEDS, TrainScene
    from app.scenes.train.controller import preset_trainer
    from sim.maze import Maze

    maze = Maze.load(data_root() / MAX_SPEED_MAZE)
    game = Game(size=(1280, 800), seed=0)
    try:
        scene = TrainScene(game, maze, algo="ddqna", seed=0, episodes=MAX_SPEED_EPISODES)
        game.push(scene)
        game.apply_pending()
        c = scene.controller
        config = c.config
        trainer = preset_trainer(maze, config, 0, start_of(config))
        evaluator = PeriodicEvaluator(maze, config, 0)
        for _ in range(warmup):
            scene.step_once()
            trainer.step()
        scene.set_speed(len(SPEEDS) - 1)
        scene.playing = True
        game.run_frames(5)  # first frames build caches
        run = trainer.runs[0]

        def headless_to(target: int) -> None:  # the bare loop, as the ``train`` command runs it
            while run.env_steps < target:
                results = trainer.step()
                if results and results[0].episode_done and evaluator.due(run.episode):
                    evaluator.run(trainer.weights(0), run.episode)

        headless_to(c.run.env_steps)
        app_steps = app_s = cli_s = 0.0
        frames = 0
        for _ in range(rounds):
            steps0, start = c.run.env_steps, time.perf_counter()
            game.clock.tick()
            while time.perf_counter() - start < seconds:
                game.tick(game.clock.tick(FPS) / 1000.0)  # as ``Game.run`` does
                frames += 1
            app_steps += c.run.env_steps - steps0
            app_s += time.perf_counter() - start
            # the same steps headless: both train with the same seed, settings and start, so they
            # walk the same episodes, and the comparison does not hang on which stretch each timed
            start = time.perf_counter()
            headless_to(c.run.env_steps)
            cli_s += time.perf_counter() - start

        def episodes(state) -> list[dict]:
            return [{k: v for k, v in row.items() if k != "seconds"} for row in state.history]

        same = run.env_steps == c.run.env_steps and episodes(run) == episodes(c.run)
    finally:
        game.shutdown()
    app_rate, cli_rate = app_steps / app_s, app_steps / cli_s
    return {
        "maze": MAX_SPEED_MAZE,
        "same_episodes": same,
        "app_steps_per_second": app_rate,
        "headless_steps_per_second": cli_rate,
        "ratio": app_rate / cli_rate if cli_rate > 0 else 0.0,
        "frames_per_second": frames / app_s,
    }


if __name__ == "__main__":
    import json

    print(json.dumps({"gui": bench_gui()}, indent=2))
