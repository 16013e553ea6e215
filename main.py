"""DDQNA Maze Lab: parse the command line and hand over to ``app.commands``.

``python main.py`` opens the app; ``python main.py --no-display`` runs the headless demo job;
``python main.py COMMAND ...`` runs one command (see ``--help``). Bad input never shows a
traceback: one line on stderr and exit code 2.
"""

from __future__ import annotations

import os
import signal
import sys

#: agents.runs.interrupts.EXIT_INTERRUPTED, without importing anything yet
_EXIT_INTERRUPTED = 130


def _stop_now(signum: int, _frame) -> None:
    """Ctrl+C or SIGTERM while the program starts, or after ``main()`` has returned (flushing,
    joining threads, atexit callbacks): nothing is being written then, so one line and the
    exit code at once, never a traceback nor "Exception ignored in atexit callback" with exit 0."""
    try:
        if "multiprocessing" in sys.modules:  # idle study workers must not outlive us
            for child in sys.modules["multiprocessing"].active_children():
                child.terminate()
        os.write(2, f"interrupted ({signal.Signals(signum).name})\n".encode())
    finally:
        os._exit(_EXIT_INTERRUPTED)


def _stop_at_once() -> None:
    """Make SIGINT and SIGTERM call :func:`_stop_now` (an ignored signal stays ignored)."""
    for signum in (signal.SIGINT, signal.SIGTERM):
        if signal.getsignal(signum) is not signal.SIG_IGN:
            signal.signal(signum, _stop_now)


if __name__ == "__main__":
    _stop_at_once()  # before the first import; main() installs the handlers that save work

import argparse  # noqa: E402


class OneLineParser(argparse.ArgumentParser):
    """An ArgumentParser whose usage errors are one line on stderr and exit code 2."""

    def error(self, message: str):
        """Print ``main.py COMMAND: error: ...`` alone and exit 2 (no usage block)."""
        self.exit(2, f"{self.prog}: error: {message} (see --help)\n")


def seed_arg(text: str) -> int:
    """``--seed``: a non-negative integer (gymnasium refuses negative seeds)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid seed {text!r}: use a non-negative integer") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"invalid seed {value}: use a non-negative integer")
    return value


def path_arg(text: str) -> str:
    """``--out``: a path that is not empty (``""`` would write into the current folder)."""
    if not text.strip():
        raise argparse.ArgumentTypeError("an empty path: name the file or folder to write")
    return text


def threads_arg(text: str) -> int:
    """``--threads``: a whole number from 1 to 256."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"invalid thread count {text!r}: use a whole number from 1"
        ) from None
    if not 1 <= value <= 256:
        raise argparse.ArgumentTypeError(f"invalid thread count {value}: use 1 to 256")
    return value


def build_parser() -> argparse.ArgumentParser:
    """The argument parser for every command of DESIGN section 9."""
    parser = OneLineParser(
        prog="main.py",
        description="DDQNA Maze Lab: build grid mazes and watch Double DQN with A* guidance learn to cross them.",
    )
    parser.add_argument(
        "--no-display",
        action="store_true",
        help="use SDL's dummy drivers; without a command, run the demo job",
    )
    parser.add_argument(
        "--threads",
        type=threads_arg,
        default=1,
        help="torch threads per process (default 1: the networks are tiny, more threads only wait)",
    )
    parser.add_argument(
        "--ui-scale",
        type=float,
        default=None,
        choices=(1.0, 1.5, 2.0),
        help="text and widget scale for projectors",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=OneLineParser)

    p = sub.add_parser("generate", help="write a random solvable maze")
    p.add_argument("--rows", type=int, default=10, help="grid rows (3-64, default 10)")
    p.add_argument("--cols", type=int, default=10, help="grid columns (3-64, default 10)")
    p.add_argument("--dynamic", type=int, default=1, help="number of dynamic obstacles")
    p.add_argument(
        "--density",
        type=float,
        default=None,
        help="wall density (default 0.20, chosen by measurement: see the README)",
    )
    p.add_argument(
        "--seed",
        type=seed_arg,
        default=0,
        help="generator seed (default 0): the same seed gives the same maze",
    )
    p.add_argument(
        "--placement",
        choices=("random", "on_path"),
        default="random",
        help="where obstacles start: anywhere free, or on the middle third of the shortest path",
    )
    p.add_argument("--name", default=None, help="the maze's name (default: from the size and seed)")
    p.add_argument("--out", type=path_arg, required=True, help="maze file to write (.yaml)")
    p.add_argument("--force", action="store_true", help="replace --out even when it is not a maze file")

    p = sub.add_parser("plan", help="print the A* path and its cost")
    p.add_argument("maze", help="the maze file")

    p = sub.add_parser("train", help="train an agent on a maze, with a progress bar")
    p.add_argument("maze", nargs="?", default=None, help="the maze file to train on (or give --mazes SPEC)")
    p.add_argument(
        "--algo",
        default=None,
        help="ddqna, ddqn-star, ddqn, ppo or a2c (default: the --config file's, else ddqna)",
    )
    p.add_argument("--episodes", type=int, default=None, help="training episodes (default 2000)")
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
        help="named settings under the rest: classroom (the app's default, beyond the paper) or paper "
        "(the paper's DDQNA); see agents/learning/presets.py",
    )
    p.add_argument("--config", default=None, help="YAML file of agent settings")
    p.add_argument(
        "--set", action="append", default=[], metavar="KEY=VALUE", help="override one agent setting"
    )
    p.add_argument(
        "--obs",
        choices=("position", "local", "onehot"),
        default=None,
        help="observation: position (the paper's), local, or onehot (default: position; local with --mazes)",
    )
    p.add_argument("--mazes", default=None, help="train on a maze family: a folder or random:RxC:...")
    p.add_argument(
        "--test-episodes",
        type=int,
        default=None,
        help="test episodes after training (default 100; 0: none; with --resume, the run's own)",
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
        "(default 50; 0: off; with --resume, the run's own)",
    )
    p.add_argument(
        "--eval-episodes",
        type=int,
        default=None,
        metavar="N",
        help="test episodes of each periodic evaluation (default 10; with --resume, the run's own)",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar")

    p = sub.add_parser("test", help="run test episodes, write DIR/test.json")
    p.add_argument("target", help="a run folder, or a planner: astar-static, astar-replan, dstar-lite")
    p.add_argument("--episodes", type=int, default=100, help="test episodes (default 100)")
    p.add_argument(
        "--seed", type=seed_arg, default=None, help="test seed (default: the run's own seed; 0 for planners)"
    )
    p.add_argument("--maze", default=None, help="maze file (default: the run's own maze)")
    p.add_argument("--mazes", default=None, help="test on a maze family: a folder or random:RxC:...")
    p.add_argument("--out", type=path_arg, default=None, help="output folder (planners)")

    p = sub.add_parser("screenshot", help="render the maze view headless to a PNG")
    p.add_argument("maze", help="the maze file to draw")
    p.add_argument("--run", default=None, help="draw this run's test path")
    p.add_argument("--out", type=path_arg, required=True, help="the PNG to write (atomically)")
    p.add_argument("--cell", type=int, default=48, help="pixels per cell")

    p = sub.add_parser("experiment", help="a whole study: runs, statistics, report, plots")
    p.add_argument(
        "config", help="the study's YAML file (format ddqna-experiment/1), e.g. assets/experiments/paper.yaml"
    )
    p.add_argument(
        "--out",
        type=path_arg,
        required=True,
        help="the study folder: runs/, results.csv, report.md, plots/ (resumed if it exists)",
    )
    p.add_argument("--workers", type=int, default=None, help="parallel jobs (default: all cores)")
    p.add_argument(
        "--backend",
        choices=("local", "ray"),
        default="local",
        help="where jobs run: local processes or a Ray cluster",
    )
    p.add_argument(
        "--ray-address", default=None, help="address of a running Ray cluster (with --backend ray)"
    )
    p.add_argument(
        "--only",
        default=None,
        metavar="ALGOS",
        help="comma-separated algorithms to train now (e.g. ddqna,ppo); the report covers every finished run",
    )
    p.add_argument(
        "--report-only",
        action="store_true",
        help="train nothing: write the report from the runs that have finished",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar")

    p = sub.add_parser("bench", help="the performance benchmark, as JSON")
    p.add_argument("--only", default=None, help="comma-separated: env,guidance,train,study,projection,gui")
    p.add_argument("--quick", action="store_true", help="shorter timings (for tests)")
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the process exit code (130 after Ctrl+C or SIGTERM, one line)."""
    import signal

    from agents.runs.interrupts import EXIT_INTERRUPTED, SIGNALS, install_handlers

    previous = {signum: signal.getsignal(signum) for signum in SIGNALS}
    install_handlers()  # first, so a Ctrl+C during the imports below is one line too
    try:
        args = build_parser().parse_args(argv)
        from agents.threads import use_threads

        use_threads(args.threads)  # before any command imports torch
        from app.commands import dispatch

        return dispatch(args)
    except KeyboardInterrupt as exc:
        print(str(exc) or "interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    finally:
        for signum, handler in previous.items():  # main() may be called in-process (tests)
            if handler is not None:
                signal.signal(signum, handler)


if __name__ == "__main__":
    try:
        code = main()
    except KeyboardInterrupt as exc:  # a signal while main() printed its line or restored handlers
        os.write(2, f"{str(exc) or 'interrupted'}\n".encode("utf-8", "replace"))
        code = _EXIT_INTERRUPTED
    _stop_at_once()  # main() restored them already; this also covers a main() that did not
    sys.exit(code)
