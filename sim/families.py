"""Maze families for multi-maze training and generalisation tests.

A family spec is either a folder of maze files, or
``random:ROWSxCOLS:density=D:dynamic=K:count=N:seed=S`` — N generated mazes with seeds
S, S+1, ..., S+N-1 (so two specs with disjoint seed ranges never share a maze).
"""

from __future__ import annotations

from pathlib import Path

from sim.constants import MAX_SIZE, MIN_SIZE
from sim.generate import DEFAULT_DENSITY, generate_maze
from sim.maze import Maze, MazeError

MAX_FAMILY_SIZE = 100_000
#: the most grid cells a ``random:`` family may generate: building one takes about 2 ms per
#: 100 cells here, so this is some seconds; 100,000 mazes of 64x64 took over 5 minutes
#: before a word was printed
MAX_FAMILY_CELLS = 1_000_000
RANDOM_KEYS = {"density": float, "dynamic": int, "count": int, "seed": int, "placement": str}


def parse_family(spec: str) -> list[Maze]:
    """The mazes a family spec names; a bad spec raises ``MazeError`` saying how to write it."""
    if spec.startswith("random:"):
        return _random_family(spec)
    folder = Path(spec)
    if not folder.is_dir():
        raise MazeError(
            f"--mazes {spec}: neither a folder of maze files nor random:ROWSxCOLS:density=D:dynamic=K:count=N:seed=S"
        )
    files = sorted(folder.glob("*.yaml"))
    if not files:
        raise MazeError(f"--mazes {spec}: the folder holds no .yaml maze files")
    if len(files) > MAX_FAMILY_SIZE:
        raise MazeError(f"--mazes {spec}: more than {MAX_FAMILY_SIZE} maze files")
    return [Maze.load(f) for f in files]


def _random_family(spec: str) -> list[Maze]:
    usage = "use random:ROWSxCOLS:density=D:dynamic=K:count=N:seed=S, e.g. random:10x10:density=0.2:dynamic=1:count=500:seed=0"
    parts = spec.split(":")
    try:
        rows, cols = (int(v) for v in parts[1].lower().split("x"))
    except (IndexError, ValueError):
        raise MazeError(f"--mazes {spec}: the size must be ROWSxCOLS; {usage}") from None
    values: dict[str, object] = {
        "density": DEFAULT_DENSITY,
        "dynamic": 1,
        "count": 100,
        "seed": 0,
        "placement": "random",
    }
    for part in parts[2:]:
        key, _, raw = part.partition("=")
        if key not in RANDOM_KEYS or not raw:
            raise MazeError(f"--mazes {spec}: unknown or empty field {part!r}; {usage}")
        try:
            values[key] = RANDOM_KEYS[key](raw)
        except ValueError:
            raise MazeError(
                f"--mazes {spec}: {key} must be a {RANDOM_KEYS[key].__name__}, got {raw!r}"
            ) from None
    count = int(values["count"])
    if not 1 <= count <= MAX_FAMILY_SIZE:
        raise MazeError(f"--mazes {spec}: count must be between 1 and {MAX_FAMILY_SIZE}")
    if (
        MIN_SIZE <= rows <= MAX_SIZE
        and MIN_SIZE <= cols <= MAX_SIZE
        and count * rows * cols > MAX_FAMILY_CELLS
    ):
        most = MAX_FAMILY_CELLS // (rows * cols)
        raise MazeError(
            f"--mazes {spec}: {count} mazes of {rows}x{cols} are {count * rows * cols:,} cells to generate; "
            f"the limit is {MAX_FAMILY_CELLS:,} (count={most} at this size), or save the mazes to a folder"
        )
    seed = int(values["seed"])
    try:
        return [
            generate_maze(
                rows,
                cols,
                density=float(values["density"]),
                n_dynamic=int(values["dynamic"]),
                seed=seed + i,
                placement=str(values["placement"]),
                name=f"random-{rows}x{cols}-s{seed + i}",
            )
            for i in range(count)
        ]
    except ValueError as exc:
        raise MazeError(f"--mazes {spec}: {exc}") from None
