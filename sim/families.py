"""Maze families for multi-maze training and generalisation tests.

A family spec is either a folder of maze files, or
``random:ROWSxCOLS:density=D:dynamic=K:count=N:seed=S`` — N generated mazes with seeds
S, S+1, ..., S+N-1 (so two specs with disjoint seed ranges never share a maze). ``dynamic=A-B``
gives the mazes A, A+1, ..., B moving obstacles in turn (maze seed S+i has A + i mod (B-A+1)),
so a family of 1-3 obstacles holds each count equally often. Specs joined by ``+`` are one family
of all their mazes, in order (a mix of sizes: ``random:10x10:count=2000+random:15x15:count=1000``).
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
RANDOM_KEYS = {"density": float, "dynamic": str, "count": int, "seed": int, "placement": str}


def _is_dir(spec: str) -> bool:
    """``Path(spec).is_dir()``, False for a spec no file system takes as a name (a join of
    specs longer than 255 characters raised "File name too long")."""
    try:
        return Path(spec).is_dir()
    except (OSError, ValueError):
        return False


def parse_family(spec: str) -> list[Maze]:
    """The mazes a family spec names; a bad spec raises ``MazeError`` saying how to write it."""
    if "+" in spec and not _is_dir(spec):
        parts = spec.split("+")
        # the limits hold for the whole join, checked before any part is built: eight parts
        # each under the cell limit generated for minutes where their sum is refused at once
        sizes = [_random_size(part) for part in parts if part.startswith("random:")]
        count = sum(n for n, _r, _c in sizes)
        cells = sum(n * r * c for n, r, c in sizes)
        if count > MAX_FAMILY_SIZE:
            raise MazeError(f"--mazes {_short(spec)}: {count} mazes; the limit is {MAX_FAMILY_SIZE}")
        if cells > MAX_FAMILY_CELLS:
            raise MazeError(
                f"--mazes {_short(spec)}: its {len(parts)} parts are {count} mazes, {cells:,} cells to generate; "
                f"the limit is {MAX_FAMILY_CELLS:,} for the whole family, or save the mazes to a folder"
            )
        mazes = [maze for part in parts for maze in parse_family(part)]
        if len(mazes) > MAX_FAMILY_SIZE:
            raise MazeError(f"--mazes {_short(spec)}: more than {MAX_FAMILY_SIZE} mazes")
        return mazes
    if spec.startswith("random:"):
        return _random_family(spec)
    folder = Path(spec)
    if not _is_dir(spec):
        raise MazeError(
            f"--mazes {spec}: neither a folder of maze files nor random:ROWSxCOLS:density=D:dynamic=K:count=N:seed=S"
        )
    files = sorted(folder.glob("*.yaml"))
    if not files:
        raise MazeError(f"--mazes {spec}: the folder holds no .yaml maze files")
    if len(files) > MAX_FAMILY_SIZE:
        raise MazeError(f"--mazes {spec}: more than {MAX_FAMILY_SIZE} maze files")
    return [Maze.load(f) for f in files]


def _short(spec: str, limit: int = 120) -> str:
    """A long join shown by its start and end (a 300-character line says nothing more)."""
    return spec if len(spec) <= limit else f"{spec[: limit // 2]}...{spec[-limit // 2 :]}"


def _random_size(spec: str) -> tuple[int, int, int]:
    """(count, rows, cols) of a ``random:`` spec, checked as ``_random_family`` checks it, but
    nothing generated; (0, 0, 0) for a size out of range (refused when the part is built)."""
    values = _random_values(spec)
    rows, cols, count = int(values["rows"]), int(values["cols"]), int(values["count"])
    if not (MIN_SIZE <= rows <= MAX_SIZE and MIN_SIZE <= cols <= MAX_SIZE):
        return 0, 0, 0
    return count, rows, cols


def _random_values(spec: str) -> dict[str, object]:
    """The fields of a ``random:`` spec with their defaults; ``MazeError`` for a bad one."""
    usage = "use random:ROWSxCOLS:density=D:dynamic=K:count=N:seed=S, e.g. random:10x10:density=0.2:dynamic=1:count=500:seed=0"
    parts = spec.split(":")
    try:
        rows, cols = (int(v) for v in parts[1].lower().split("x"))
    except (IndexError, ValueError):
        raise MazeError(f"--mazes {spec}: the size must be ROWSxCOLS; {usage}") from None
    values: dict[str, object] = {
        "density": DEFAULT_DENSITY,
        "dynamic": "1",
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
    values["rows"], values["cols"] = rows, cols
    return values


def _random_family(spec: str) -> list[Maze]:
    """The mazes of one ``random:`` spec, generated (the cell limit checked first)."""
    values = _random_values(spec)
    rows, cols, count = int(values["rows"]), int(values["cols"]), int(values["count"])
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
    low, high = _dynamic_range(spec, str(values["dynamic"]))
    try:
        return [
            generate_maze(
                rows,
                cols,
                density=float(values["density"]),
                n_dynamic=low + i % (high - low + 1),
                seed=seed + i,
                placement=str(values["placement"]),
                name=f"random-{rows}x{cols}-s{seed + i}",
            )
            for i in range(count)
        ]
    except ValueError as exc:
        raise MazeError(f"--mazes {spec}: {exc}") from None


def _dynamic_range(spec: str, raw: str) -> tuple[int, int]:
    """``dynamic=K`` -> (K, K); ``dynamic=A-B`` -> (A, B); anything else is a ``MazeError``."""
    low, dash, high = raw.partition("-")
    try:
        bounds = (int(low), int(high) if dash else int(low))
    except ValueError:
        raise MazeError(f"--mazes {spec}: dynamic must be a count K or a range A-B, got {raw!r}") from None
    if bounds[0] > bounds[1]:
        raise MazeError(f"--mazes {spec}: dynamic={raw}: the range's first count must not be above its last")
    return bounds
