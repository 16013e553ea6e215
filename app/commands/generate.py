"""``generate``: write a random solvable maze file."""

from __future__ import annotations

from pathlib import Path

from app.commands import UserError
from sim.generate import DEFAULT_DENSITY, generate_maze


def run(args) -> int:
    """Generate the maze described by ``args`` and write it to ``args.out``."""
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
        raise UserError(f"{args.out}: cannot write ({exc.strerror or exc})") from None
    print(
        f"wrote {args.out}: {maze.rows}x{maze.cols}, {len(maze.obstacles)} dynamic obstacle(s), start {list(maze.start)}, goal {list(maze.goal)}"
    )
    return 0
