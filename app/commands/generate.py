"""``generate``: write a random solvable maze file."""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from app.commands import UserError
from app.commands.args import path_arg, seed_arg
from infra.names import printable

#: What ``main.py --help`` says the command does.
HELP = "write a random solvable maze"


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The ``generate`` command's arguments."""
    p.add_argument("--rows", type=int, default=10, help="grid rows (3-64, default 10)")
    p.add_argument("--cols", type=int, default=10, help="grid columns (3-64, default 10)")
    p.add_argument("--dynamic", type=int, default=1, help="number of dynamic obstacles")
    p.add_argument(
        "--density",
        type=float,
        default=None,
        help="wall density (default 0.20, chosen by measurement: see docs/design.md)",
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
    p.add_argument(
        "--force", action="store_true", help="replace --out when it exists (never a folder or a link)"
    )


def check_out(out: Path, force: bool) -> None:
    """Refuse a folder and a link always, and without ``force`` any file already there: a
    file that only starts like a maze may hold work the new maze would replace, and a link
    is someone's pointer to another file, which a maze must neither reach nor replace."""
    if os.path.islink(out):
        raise UserError(f"--out {printable(out)}: is a link; give the path of the maze file itself")
    if os.path.isdir(out):
        raise UserError(f"--out {printable(out)}: is a folder; give the maze file to write")
    if os.path.lexists(out) and not force:
        raise UserError(
            f"--out {printable(out)}: already exists; choose another name, or add --force to replace it"
        )


def run(args) -> int:
    """Generate the maze described by ``args`` and write it to ``args.out``."""
    check_out(Path(args.out), getattr(args, "force", False))
    from sim.generate import (
        DEFAULT_DENSITY,
        generate_maze,
    )  # numpy and yaml: not loaded while the command line is parsed

    density = DEFAULT_DENSITY if args.density is None else args.density
    try:
        maze = generate_maze(
            args.rows,
            args.cols,
            density=density,
            n_dynamic=args.dynamic,
            seed=args.seed,
            placement=args.placement,
            name=args.name or Path(args.out).stem,
        )
    except ValueError as exc:
        raise UserError(str(exc)) from None
    try:
        maze.save(args.out)
    except OSError as exc:
        raise UserError(f"{printable(args.out)}: cannot write ({exc.strerror or exc})") from None
    print(
        f"wrote {printable(args.out)}: {maze.rows}x{maze.cols}, {len(maze.obstacles)} dynamic obstacle(s), start {list(maze.start)}, goal {list(maze.goal)}"
    )
    return 0
