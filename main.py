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
import importlib  # noqa: E402


class OneLineParser(argparse.ArgumentParser):
    """An ArgumentParser whose usage errors are one line on stderr and exit code 2."""

    def error(self, message: str):
        """Print ``main.py COMMAND: error: ...`` alone and exit 2 (no usage block)."""
        self.exit(2, f"{self.prog}: error: {message} (see --help)\n")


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
    """The argument parser for every command (each command module adds its own arguments;
    docs/usage.md lists them)."""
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
    # each command module owns its arguments; importing one loads neither torch nor numpy
    from app.commands import COMMANDS

    for name, module_name in COMMANDS.items():
        module = importlib.import_module(f"app.commands.{module_name}")
        module.add_arguments(sub.add_parser(name, help=module.HELP))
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


def cli() -> None:
    """``python main.py`` and the installed ``ddqna-maze-lab`` command: :func:`main`, then exit
    with its code, a signal before or after it being one line too."""
    _stop_at_once()  # the installed command's imports are done already; main() installs its own
    try:
        code = main()
    except KeyboardInterrupt as exc:  # a signal while main() printed its line or restored handlers
        os.write(2, f"{str(exc) or 'interrupted'}\n".encode("utf-8", "replace"))
        code = _EXIT_INTERRUPTED
    _stop_at_once()  # main() restored them already; this also covers a main() that did not
    sys.exit(code)


if __name__ == "__main__":
    cli()
