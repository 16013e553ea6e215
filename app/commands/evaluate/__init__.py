"""``test DIR ...`` (a trained run) or ``test PLANNER --maze M ... --out DIR``: write test.json.

The ``test`` command lives in a package named ``evaluate`` so that test tools do not take it for
tests. Its arguments are here; the work is in ``work`` (it imports torch, so it loads
only when the command runs, never while the command line is parsed).
"""

from __future__ import annotations

import argparse

from app.commands.args import path_arg, seed_arg

#: What ``main.py --help`` says the command does.
HELP = "run test episodes, write DIR/test.json"


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The ``test`` command's arguments."""
    p.add_argument(
        "target",
        help="a run folder, a planner (astar-static, astar-replan, dstar-lite) or a shipped agent (seeing-agent)",
    )
    p.add_argument("--episodes", type=int, default=100, help="test episodes (default 100)")
    p.add_argument(
        "--seed", type=seed_arg, default=None, help="test seed (default: the run's own seed; 0 for planners)"
    )
    p.add_argument("--maze", default=None, help="maze file (default: the run's own maze)")
    p.add_argument("--mazes", default=None, help="test on a maze family: a folder or random:RxC:...")
    p.add_argument("--out", type=path_arg, default=None, help="output folder (planners)")
    p.add_argument(
        "--mode",
        choices=("greedy", "dropout", "sampled"),
        default="greedy",
        help="how a run acts: greedy (default: argmax, dropout off), dropout (a DQN-family network "
        "with its training dropout on, masks drawn from the test seed) or sampled (PPO / A2C); "
        "without --out another mode than greedy writes DIR/test_<mode>.json beside test.json",
    )


def run(args) -> int:
    """Run the command (``work.run``)."""
    from app.commands.evaluate.work import run  # torch: only when the command runs

    return run(args)
