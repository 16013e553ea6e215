"""``train MAZE --algo NAME --episodes N --seed S --out DIR`` and ``train --resume DIR``.

The command's arguments are here; the work is in ``work`` (it imports torch, so it loads
only when the command runs, never while the command line is parsed).
"""

from __future__ import annotations

import argparse
import dataclasses

from agents.learning.algorithms import DEFAULT_ALGO, listed
from agents.learning.config import EVAL_EPISODES, EVAL_EVERY, TEST_EPISODES, AgentConfig
from app.commands.args import path_arg, seed_arg
from sim.options import ENV_DEFAULTS, OBSERVATIONS

#: What ``main.py --help`` says the command does.
HELP = "train an agent on a maze, with a progress bar"
#: how a new run is tested unless the command line says otherwise (``RunSpec.testing``'s keys)
TESTING_DEFAULTS = {"test_episodes": TEST_EPISODES, "eval_every": EVAL_EVERY, "eval_episodes": EVAL_EPISODES}
#: the training budget a run has unless its settings say otherwise
EPISODES = next(f.default for f in dataclasses.fields(AgentConfig) if f.name == "episodes")


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The ``train`` command's arguments."""
    p.add_argument("maze", nargs="?", default=None, help="the maze file to train on (or give --mazes SPEC)")
    p.add_argument(
        "--algo",
        default=None,
        help=f"{listed()} (default: the --config file's, else {DEFAULT_ALGO})",
    )
    p.add_argument("--episodes", type=int, default=None, help=f"training episodes (default {EPISODES})")
    p.add_argument(
        "--seed",
        type=seed_arg,
        default=None,
        help="seed of the network, exploration, replay and obstacles (default 0)",
    )
    p.add_argument(
        "--out",
        type=path_arg,
        default=None,
        help="run folder (default saves/runs/<maze>__<algo>__<seed>__<time>)",
    )
    p.add_argument(
        "--preset",
        default=None,
        help="named settings under the rest: classroom (the app's default, beyond the paper: the "
        "shipped seeing agent trained on this maze), paper "
        "(the paper's DDQNA) or, with --mazes, seeing (the shipped seeing agent's recipe); "
        "see agents/learning/presets.py",
    )
    p.add_argument("--config", default=None, help="YAML file of agent settings")
    p.add_argument(
        "--set", action="append", default=[], metavar="KEY=VALUE", help="override one agent setting"
    )
    p.add_argument(
        "--obs",
        choices=OBSERVATIONS,
        default=None,
        help=f"observation: position (the paper's), local, or onehot (default: {ENV_DEFAULTS.obs}; local with --mazes)",
    )
    p.add_argument("--mazes", default=None, help="train on a maze family: a folder or random:RxC:...")
    p.add_argument(
        "--test-episodes",
        type=int,
        default=None,
        help=f"test episodes after training (default {TESTING_DEFAULTS['test_episodes']}; 0: none; "
        "with --resume, the run's own)",
    )
    p.add_argument(
        "--resume", default=None, metavar="DIR", help="continue the run in DIR from its checkpoint"
    )
    p.add_argument(
        "--init-from",
        default=None,
        metavar="RUN",
        help="the paper's sequential protocol: start from the run folder RUN's agent (weights, and "
        "target, optimizer and replay as the carry_* settings say), epsilon reset",
    )
    p.add_argument(
        "--restart",
        action="store_true",
        help="with --resume DIR: train that run again from episode 0 with its run.yaml (any algorithm)",
    )
    p.add_argument(
        "--checkpoint-every",
        type=int,
        default=100,
        metavar="K",
        help="checkpoint every K episodes (and on Ctrl+C)",
    )
    p.add_argument(
        "--eval-every",
        type=int,
        default=None,
        metavar="K",
        help="every K episodes, greedy test episodes (no A*, epsilon 0) to eval.csv "
        f"(default {TESTING_DEFAULTS['eval_every']}; 0: off; with --resume, the run's own)",
    )
    p.add_argument(
        "--eval-episodes",
        type=int,
        default=None,
        metavar="N",
        help=f"test episodes of each periodic evaluation (default {TESTING_DEFAULTS['eval_episodes']}; "
        "with --resume, the run's own)",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def run(args) -> int:
    """Run the command (``work.run``)."""
    from app.commands.train.work import run

    return run(args)
