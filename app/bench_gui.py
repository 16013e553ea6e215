"""``bench_gui()``: the frame budget of the train scene, measured headless (``bench --only gui``).

Drives the real ``Game`` loop with the train scene on ``saves/mazes/paper/env-11-k3.yaml``,
every overlay on (A* path, Q heatmap, trail) at the fastest speed, and times each frame.
In the same call it times the bare ``Trainer.step()`` loop on the same maze and settings, so
``train_steps_per_second`` can be compared with ``headless_steps_per_second`` (target >= 50 %).
"""

from __future__ import annotations

import os
import time

import numpy as np

BENCH_MAZE = "saves/mazes/paper/env-11-k3.yaml"
WARMUP_STEPS = 200


def headless_steps_per_second(maze, config, seed: int, seconds: float) -> float:
    """Steps per second of the bare trainer loop after a warm-up (as the ``train`` command runs it)."""
    from agents.learning.trainer import Trainer

    trainer = Trainer.single(maze, config, seed)
    for _ in range(WARMUP_STEPS):
        trainer.step()
    n, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds and not trainer.finished:
        trainer.step()
        n += 1
    return n / (time.perf_counter() - start)


def bench_gui(frames: int = 600) -> dict:
    """p50 / p95 frame time (ms) and training steps/s of the train scene, and the headless steps/s."""
    os.environ["SDL_VIDEODRIVER"] = "dummy"
    os.environ["SDL_AUDIODRIVER"] = "dummy"
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
    import torch

    torch.set_num_threads(1)
    from app import data_root
    from app.core.game import Game
    from app.scenes.train import SPEEDS, TrainScene
    from sim.maze import Maze

    maze = Maze.load(data_root() / BENCH_MAZE)
    game = Game(size=(1280, 800), seed=0)
    scene = TrainScene(game, maze, algo="ddqna", seed=0)
    game.push(scene)
    game.apply_pending()
    scene.show_astar = scene.show_q = scene.show_trail = True
    for _ in range(WARMUP_STEPS):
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
    headless = headless_steps_per_second(maze, config, 0, seconds=max(2.0, min(elapsed, 6.0)))
    return {
        "frame_ms_p50": float(np.percentile(times, 50)),
        "frame_ms_p95": float(np.percentile(times, 95)),
        "train_steps_per_second": gui_steps / elapsed if elapsed > 0 else 0.0,
        "headless_steps_per_second": headless,
    }


if __name__ == "__main__":
    import json

    print(json.dumps({"gui": bench_gui()}, indent=2))
