"""Train one maze in the app's real window at max speed and time it (``README.md`` here).

    DISPLAY=:98 .venv/bin/python docs/results/classroom-seeing/app_run.py MAZE [--agent classroom|onehot]
        [--until obstacle] [--shot PNG] [--json OUT]

The app's own loop (``Game.tick`` under the 60 Hz clock, as ``Game.run`` does) with the train view
on MAZE, the speed slider at max, from Play to the end of the run: the wall time a class waits.
``--agent onehot`` trains the one-hot cell with the move mask (the default before); ``--until
obstacle`` stops as soon as the panel explains a greedy test that ran into an obstacle, and
``--shot`` then takes the screen with ImageMagick's ``import -window root`` (an X server).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[3]
sys.path.insert(0, str(ROOT))


def main() -> None:
    """Parse the arguments, run the window, print (and write) the figures."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("maze")
    parser.add_argument("--agent", choices=("classroom", "onehot"), default="classroom")
    parser.add_argument("--until", choices=("finished", "obstacle"), default="finished")
    parser.add_argument("--shot", default=None)
    parser.add_argument("--json", default=None)
    args = parser.parse_args()
    import torch

    torch.set_num_threads(1)
    from agents.learning.config import AgentConfig
    from app.core.game import FPS, Game
    from app.scenes.train import SPEEDS, TrainScene
    from sim.maze import Maze

    maze = Maze.load(args.maze)
    config = None
    if args.agent == "onehot":
        config = AgentConfig.for_algo("ddqna", obs="onehot", action_mask=True)
    game = Game(size=(1280, 800), seed=0)
    scene = TrainScene(game, maze, algo="ddqna", seed=0, config=config)
    game.push(scene)
    game.apply_pending()
    c = scene.controller
    scene.set_speed(len(SPEEDS) - 1)
    scene.playing = True
    frames, start = 0, time.perf_counter()
    game.clock.tick()
    while game.running and not c.finished:
        game.tick(game.clock.tick(FPS) / 1000.0)
        frames += 1
        found = c.diagnosis()
        if args.until == "obstacle" and found is not None and found.kind == "obstacle":
            scene.playing = False
            break
    c.finish_evaluation()  # the last greedy test, which the next frames would finish
    wall = time.perf_counter() - start
    for _ in range(5):  # the last test's point and its explanation on screen
        game.tick(1 / FPS)
    if args.shot:
        subprocess.run(["import", "-window", "root", args.shot], check=True)
    figures = {
        "maze": maze.name,
        "agent": args.agent,
        "episodes": c.episodes_done,
        "wall_seconds": wall,
        "train_seconds": c.train_seconds,
        "env_steps": c.run.env_steps,
        "frames_per_second": frames / wall if wall > 0 else 0.0,
        "started_from": c.run.started_from,
        "eval": [{k: v for k, v in row.items() if k != "endings"} for row in c.eval_rows],
    }
    game.shutdown()
    print(json.dumps(figures, indent=1))
    if args.json:
        Path(args.json).write_text(json.dumps(figures, indent=1) + "\n")


if __name__ == "__main__":
    main()
