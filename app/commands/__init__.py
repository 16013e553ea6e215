"""One module per command of the command line (docs/usage.md); ``dispatch`` runs the one asked for.

Every command raises ``UserError`` (or a layer's own error type) for bad input; ``dispatch``
turns those into one line on stderr and exit code 2, never a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys

from agents.errors import AgentError
from agents.runs.interrupts import EXIT_INTERRUPTED
from infra.names import printable

#: command name -> module under app.commands with ``run(args) -> int``
COMMANDS = {
    "generate": "generate",
    "plan": "plan",
    "train": "train",
    "test": "evaluate",
    "screenshot": "screenshot",
    "experiment": "experiment",
    "bench": "bench",
}


class UserError(Exception):
    """Bad input from the user: shown as one line, exit code 2."""


def user_error_types() -> tuple[type[BaseException], ...]:
    """Every exception type that means 'bad input' rather than a bug."""
    from sim.maze import MazeError  # numpy and yaml: not loaded while the command line is parsed

    return (UserError, MazeError, AgentError)


def use_dummy_drivers() -> None:
    """SDL's dummy video and audio drivers: never open a window or a sound device."""
    os.environ["SDL_VIDEODRIVER"] = "dummy"
    os.environ["SDL_AUDIODRIVER"] = "dummy"


def dispatch(args: argparse.Namespace) -> int:
    """Run the command in ``args``; bad input -> one stderr line, exit 2."""
    if args.no_display:
        use_dummy_drivers()
    try:
        if args.command is None:
            module = importlib.import_module("app.commands.demo" if args.no_display else "app.commands.gui")
            return int(module.run(args) or 0)
        try:
            module = importlib.import_module(f"app.commands.{COMMANDS[args.command]}")
        except ModuleNotFoundError as exc:
            if exc.name and exc.name.startswith("app.commands."):
                print(f"main.py: the '{args.command}' command is not yet available", file=sys.stderr)
                return 2
            raise
        return int(module.run(args) or 0)
    except user_error_types() as exc:  # names and paths from files are shown escaped: one harmless line
        print(printable(f"error: {exc}"), file=sys.stderr)
        return 2
    except OSError as exc:  # a path the file system refuses (too long, unreadable, disk full...)
        where = f"{exc.filename}: " if exc.filename else ""
        print(printable(f"error: {where}{exc.strerror or exc}"), file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:  # Interrupted carries its own line (what was saved, how to go on)
        print(printable(str(exc) or "interrupted"), file=sys.stderr)
        return EXIT_INTERRUPTED
