"""Studies: a YAML file names mazes, algorithms, parameter grids and seeds; every
(maze, algorithm, params, seed) is one run folder (DESIGN section 8) under ``DIR/runs/``.

Config (``format: ddqna-experiment/1``; unknown keys are refused)::

    name: paper                      # defaults to the file's stem
    description: Tables 6 and 7 ...
    mazes: [saves/mazes/paper/env-01.yaml, saves/mazes/paper/env-0[2-8].yaml]   # globs allowed
    algos: [a2c, ppo, ddqn, ddqn-star, {algo: ddqna, grid: {p: [0.25, 0.5]}}]
    seeds: 3                         # a count (0, 1, 2) or a list; default 3
    episodes: 2000                   # training episodes per run
    test_episodes: 100               # test episodes per run (>= 1)
    settings: {max_steps: 1000}      # AgentConfig overrides for every run
    grid: {p: [0.25, 0.5, 0.75]}     # parameter grid for every algorithm (``p`` = guidance_p)
    tables: [algorithms]             # report sections: algorithms, ablation-p, scalability, reward-shaping
    stack: 8                         # most DQN-family runs trained together in one stacked trainer

Maze paths are resolved against the config's folder first, then the project root. A run's
folder is ``<maze>__<algo>[__p=0.25]__s<seed>`` (only grid parameters appear in the name).

**Packing.** The DQN-family runs that may share one stacked update (same algorithm and the
same ``agents.learning.ddqn.SHARED_SETTINGS``) are cut, in grid order, into the fewest batches of at
most ``stack`` runs, with sizes as equal as possible; ``ppo`` / ``a2c`` runs are one job
each. Packing depends only on the config, never on the backend or the worker count, and a
stacked run's numbers depend on its batch (the dropout stream is seeded by the whole batch),
so the same config gives the same numbers on ``local`` and ``ray`` with any ``--workers``.

**Resuming.** A run is finished when its ``test.json`` is valid (the expected keys, algo,
maze, seed and test episode count) beside a ``run.yaml`` whose settings equal the config's.
Finished runs are skipped. A batch with some members finished trains only its unfinished
members: a run trains bit for bit as it would alone or in any batch (one generator per run
for every draw), so a study killed and restarted ends with exactly the numbers of an
uninterrupted one.

**Jobs** run in worker processes (``local``, the ``spawn`` context, one torch thread each) or
as Ray tasks (``ray``). A job trains into a scratch folder and returns the run folders as
bytes; the driver writes them into ``DIR/runs/`` with ``test.json`` last, each file atomic, so
a run folder is never seen finished while half-written, and workers on other machines need
no shared disk. ``DIR/study.json`` records the wall time of every session and the worker
time of every job, split by algorithm.
"""

from __future__ import annotations

import glob
import hashlib
import json
import math
import os
import shutil
import socket
import sys
import tempfile
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import yaml

from agents.errors import AgentError
from agents.learning.config import DQN_ALGOS, SB3_ALGOS, TRAINABLE_ALGOS, AgentConfig
from agents.learning.ddqn import SHARED_SETTINGS
from agents.runs.evaluate import SUMMARY_KEYS
from sim.fileio import atomic_write_bytes, read_input_bytes
from sim.maze import Maze, MazeError
from sim.names import printable, safe_component
from sim.yamlsafe import safe_load

EXPERIMENT_FORMAT = "ddqna-experiment/1"
STUDY_FORMAT = "ddqna-study/1"
ROOT = Path(__file__).resolve().parents[2]  # the project folder (agents/study/ is two below it)
TABLES = ("algorithms", "ablation-p", "scalability", "reward-shaping")
KNOWN_KEYS = (
    "format",
    "name",
    "description",
    "mazes",
    "algos",
    "seeds",
    "episodes",
    "test_episodes",
    "settings",
    "grid",
    "tables",
    "stack",
    "protocol",
)
#: ``independent``: every (maze, seed) trains from scratch; ``sequential``: the paper's Section
#: 4.1, one agent per (algorithm cell, seed) through the study's mazes in order
PROTOCOLS = ("independent", "sequential")
ALGO_KEYS = ("algo", "grid", "settings", "seeds")
DEFAULT_SEEDS = 3
#: K = 8 is the stacked trainer's throughput sweet spot on this machine.
DEFAULT_STACK = 8
MAX_STACK = 64
MAX_RUNS = 100_000
#: short names accepted in ``grid`` and ``settings``
PARAM_ALIASES = {"p": "guidance_p"}
#: how a grid parameter appears in a run folder's name
PARAM_TAGS = {"guidance_p": "p"}
#: settings a study may not vary per run (they define the algorithm)
FORBIDDEN_PARAMS = ("algo", "reward")
#: rough env steps per training episode under ``blocked_move: stay``, only to start the longest
#: jobs first (ddqna from the committed paper study; ddqn and ppo from single runs on env-01)
_STEPS_GUESS = {"ddqn": 115.0, "ddqn-star": 50.0, "ddqna": 20.0, "ppo": 40.0, "a2c": 80.0}
#: rough seconds per env step of one job (a stacked batch or one SB3 run), on this machine
_STEP_COST = {"dqn": 2.2e-3, "sb3": 3.5e-4}

# ---------------------------------------------------------------------------- config


@dataclass
class AlgoEntry:
    """One algorithm of a study, with its own settings and parameter grid."""

    algo: str
    settings: dict[str, Any] = field(default_factory=dict)
    grid: dict[str, list[Any]] = field(default_factory=dict)
    seeds: list[int] | None = None
    """This algorithm's seeds when they differ from the study's (e.g. more for a noisy cell)."""


@dataclass
class Study:
    """A parsed experiment config."""

    path: Path
    name: str
    description: str
    mazes: list[tuple[Path, Maze]]
    algos: list[AlgoEntry]
    seeds: list[int]
    episodes: int
    test_episodes: int
    settings: dict[str, Any]
    tables: list[str]
    stack: int
    sha256: str = ""
    protocol: str = "independent"

    @property
    def algo_names(self) -> list[str]:
        """The study's algorithm names, each once, in config order."""
        return list(dict.fromkeys(entry.algo for entry in self.algos))

    def expand(self, out_dir: str | os.PathLike) -> list["PlannedRun"]:
        """Every (maze, algorithm, params, seed) of the study as a run under ``out_dir/runs/``."""
        return expand(self, out_dir)


@dataclass
class PlannedRun:
    """One run of a study: what to train and where its folder goes."""

    name: str
    maze: Maze
    maze_path: Path
    algo: str
    params: dict[str, Any]
    """The grid parameters of this run (AgentConfig names), in grid order."""
    seed: int
    config: AgentConfig
    test_episodes: int
    out_dir: Path
    stage: int = 0
    """Index of the maze in the study's list (the sequential protocol's order)."""
    started_from: str | None = None
    """The sequential protocol: the run (folder name) this one starts from; None: from scratch."""

    @property
    def cell(self) -> str:
        """The cell's label without the maze: ``ddqna`` or ``ddqna p=0.25``."""
        return " ".join(
            [self.algo] + [f"{PARAM_TAGS.get(k, k)}={format_value(v)}" for k, v in self.params.items()]
        )


def format_value(value: Any) -> str:
    """A grid value as it appears in names and tables: 0.25, 0.5, 64, true."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        text = f"{value:.6g}"
        return text
    return str(value)


def _fail(path: Path, where: str, message: str) -> AgentError:
    return AgentError(f"{path}: {where}: {message}" if where else f"{path}: {message}")


def _canonical_param(path: Path, where: str, key: Any) -> str:
    if not isinstance(key, str):
        raise _fail(path, where, f"setting names must be text, got {key!r}")
    name = PARAM_ALIASES.get(key, key)
    known = [f for f in AgentConfig.__dataclass_fields__]
    if name not in known:
        raise _fail(
            path, where, f"unknown setting {key!r}; known settings are p (= guidance_p), {', '.join(known)}"
        )
    if name in FORBIDDEN_PARAMS:
        raise _fail(
            path,
            where,
            f"{key!r} cannot be set here: it is fixed by the algorithm (list the algorithms under 'algos')",
        )
    return name


def _settings(path: Path, where: str, data: Any) -> dict[str, Any]:
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise _fail(path, where, "must be a mapping of agent settings, e.g. {max_steps: 500}")
    out: dict[str, Any] = {}
    for key, value in data.items():
        name = _canonical_param(path, where, key)
        if name in out:
            raise _fail(path, where, f"{name!r} is given twice (p is guidance_p)")
        out[name] = value
    return out


def _grid(path: Path, where: str, data: Any) -> dict[str, list[Any]]:
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise _fail(path, where, "must map settings to lists of values, e.g. {p: [0.25, 0.5, 0.75]}")
    out: dict[str, list[Any]] = {}
    for key, values in data.items():
        name = _canonical_param(path, where, key)
        if name in out:
            raise _fail(path, where, f"{name!r} is given twice (p is guidance_p)")
        if name == "episodes":
            raise _fail(path, where, "episodes cannot be a grid parameter; write one study per budget")
        if not isinstance(values, list) or not values:
            raise _fail(path, where, f"{key!r} must be a non-empty list of values, got {values!r}")
        if not all(
            v is None or isinstance(v, (str, int, float)) for v in values
        ):  # {0: 1, '': 2} was a TypeError below
            raise _fail(path, where, f"{key!r} values must be numbers, text or true/false, got {values!r}")
        if len({json.dumps(v, sort_keys=True, default=str) for v in values}) != len(values):
            raise _fail(path, where, f"{key!r} lists a value twice")
        out[name] = list(values)
    return out


def _resolve_mazes(path: Path, data: Any) -> list[tuple[Path, Maze]]:
    if isinstance(data, str):
        data = [data]
    if not isinstance(data, list) or not data:
        raise _fail(
            path, "mazes", "must be a non-empty list of maze files, e.g. [saves/mazes/paper/env-01.yaml]"
        )
    found: list[Path] = []
    for entry in data:
        if not isinstance(entry, str) or not entry.strip():
            raise _fail(path, "mazes", f"entries must be file paths, got {entry!r}")
        matches: list[Path] = []
        for base in (path.parent, ROOT):
            pattern = entry if os.path.isabs(entry) else str(base / entry)
            if glob.has_magic(entry):
                matches = [Path(p) for p in sorted(glob.glob(pattern))]
            elif os.path.isfile(pattern):  # Path.is_file raised OSError for a too-long name
                matches = [Path(pattern)]
            if matches:
                break
        if not matches:
            raise _fail(path, "mazes", f"{entry!r} matches no file (looked in {path.parent} and {ROOT})")
        found.extend(matches)
    mazes: list[tuple[Path, Maze]] = []
    names: dict[str, Path] = {}
    for maze_path in found:
        try:
            maze = Maze.load(maze_path)
        except MazeError as exc:
            raise AgentError(f"{path}: mazes: {exc}") from None
        if maze.name in names:
            if names[maze.name].resolve() == maze_path.resolve():
                continue
            raise _fail(
                path,
                "mazes",
                f"{maze_path} and {names[maze.name]} are both named {maze.name!r}; run folders are named by maze, so rename one",
            )
        names[maze.name] = maze_path
        mazes.append((maze_path, maze))
    return mazes


def _algos(path: Path, data: Any) -> list[AlgoEntry]:
    if isinstance(data, str):
        data = [data]
    if not isinstance(data, list) or not data:
        raise _fail(path, "algos", f"must be a non-empty list of algorithms ({', '.join(TRAINABLE_ALGOS)})")
    out: list[AlgoEntry] = []
    for i, entry in enumerate(data):
        where = f"algos[{i}]"
        if isinstance(entry, str):
            entry = {"algo": entry}
        if not isinstance(entry, dict):
            raise _fail(
                path, where, "must be an algorithm name or a mapping {algo: NAME, grid: ..., settings: ...}"
            )
        unknown = [k for k in entry if k not in ALGO_KEYS]
        if unknown:
            raise _fail(path, where, f"unknown key {unknown[0]!r}; known keys are {', '.join(ALGO_KEYS)}")
        algo = entry.get("algo")
        if algo not in TRAINABLE_ALGOS:
            raise _fail(path, where, f"unknown algorithm {algo!r}; use one of {', '.join(TRAINABLE_ALGOS)}")
        out.append(
            AlgoEntry(
                algo,
                _settings(path, f"{where}.settings", entry.get("settings")),
                _grid(path, f"{where}.grid", entry.get("grid")),
                _seeds(path, entry["seeds"], f"{where}.seeds") if "seeds" in entry else None,
            )
        )
    return out


def _seeds(path: Path, data: Any, where: str = "seeds") -> list[int]:
    if data is None:
        return list(range(DEFAULT_SEEDS))
    if isinstance(data, int) and not isinstance(data, bool):
        if not 1 <= data <= 1000:
            raise _fail(path, where, f"a seed count must be in [1, 1000], got {data}")
        return list(range(data))
    if (
        isinstance(data, list)
        and data
        and all(isinstance(s, int) and not isinstance(s, bool) and s >= 0 for s in data)
    ):
        if len(set(data)) != len(data):
            raise _fail(path, where, "lists a seed twice")
        return list(data)
    raise _fail(path, where, f"must be a count (e.g. 3) or a list of non-negative integers, got {data!r}")


def _int(path: Path, key: str, value: Any, default: int, low: int, high: int) -> int:
    if value is None:
        return default
    if not isinstance(value, int) or isinstance(value, bool) or not low <= value <= high:
        raise _fail(path, key, f"must be an integer in [{low}, {high}], got {value!r}")
    return value


def load_study(path: str | os.PathLike) -> Study:
    """Read and validate an experiment config; every problem raises ``AgentError`` naming it."""
    path = Path(path)
    try:
        raw = read_input_bytes(path, 1 << 20)  # regular files only: a pipe would hang the loader
    except FileNotFoundError:
        raise AgentError(f"{path}: no such experiment config") from None
    except OSError as exc:
        raise AgentError(f"{path}: {exc.strerror}; not an experiment config") from None
    try:
        if len(raw) > 1 << 20:
            raise AgentError(f"{path}: larger than 1 MiB; not an experiment config")
        data = safe_load(raw.decode("utf-8"))  # alias bombs and 5000-digit ints are YAML errors
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        raise AgentError(
            f"{path}: not valid YAML ({problem[:160]}{where}; quote values holding [ ] or {{ }}, e.g. globs)"
        ) from None
    except UnicodeDecodeError:
        raise AgentError(f"{path}: not UTF-8 text") from None
    except RecursionError:
        raise AgentError(f"{path}: nested too deeply") from None
    if not isinstance(data, dict):
        raise AgentError(f"{path}: must be a mapping with at least 'mazes' and 'algos'")
    unknown = [k for k in data if k not in KNOWN_KEYS]
    if unknown:
        raise AgentError(f"{path}: unknown key {unknown[0]!r}; known keys are {', '.join(KNOWN_KEYS)}")
    fmt = data.get("format", EXPERIMENT_FORMAT)
    if fmt != EXPERIMENT_FORMAT:
        raise _fail(path, "format", f"is {fmt!r}; this program reads {EXPERIMENT_FORMAT!r}")
    for key in ("mazes", "algos"):
        if key not in data:
            raise _fail(path, "", f"{key!r} is missing")
    name = data.get("name", path.stem)
    if not isinstance(name, str) or not name.strip():
        raise _fail(path, "name", f"must be text, got {name!r}")
    description = data.get("description", "")
    if not isinstance(description, str):
        raise _fail(path, "description", "must be text")
    tables = data.get("tables", ["algorithms"])
    if isinstance(tables, str):
        tables = [tables]
    if not isinstance(tables, list) or not all(t in TABLES for t in tables):
        raise _fail(path, "tables", f"must list report sections among {', '.join(TABLES)}, got {tables!r}")
    settings = _settings(path, "settings", data.get("settings"))
    if "episodes" in settings and "episodes" in data:
        raise _fail(path, "settings", "episodes is set both here and at the top level; keep one")
    episodes = _int(
        path, "episodes", data.get("episodes", settings.pop("episodes", None)), 2000, 1, 1_000_000
    )
    test_episodes = _int(path, "test_episodes", data.get("test_episodes"), 100, 1, 100_000)
    stack = _int(path, "stack", data.get("stack"), DEFAULT_STACK, 1, MAX_STACK)
    protocol = data.get("protocol", "independent")
    if protocol not in PROTOCOLS:
        raise _fail(path, "protocol", f"must be one of {', '.join(PROTOCOLS)}, got {protocol!r}")
    study = Study(
        path=path,
        name=name.strip(),
        description=description.strip(),
        mazes=_resolve_mazes(path, data["mazes"]),
        algos=_algos(path, data["algos"]),
        seeds=_seeds(path, data.get("seeds")),
        episodes=episodes,
        test_episodes=test_episodes,
        settings=settings,
        tables=list(dict.fromkeys(tables)),
        stack=stack,
        sha256=hashlib.sha256(raw).hexdigest(),
        protocol=protocol,
    )
    top_grid = _grid(path, "grid", data.get("grid"))
    for i, entry in enumerate(study.algos):
        for key, values in top_grid.items():
            entry.grid.setdefault(key, values)
        if "episodes" in entry.settings:
            raise _fail(
                path, f"algos[{i}].settings", "episodes is a study-wide budget; set it at the top level"
            )
        if entry.algo != "ddqna" and (
            entry.settings.get("guidance_p") or any(v for v in entry.grid.get("guidance_p", []))
        ):
            raise _fail(
                path,
                f"algos[{i}]",
                f"p (guidance_p) applies to ddqna only; {entry.algo} never takes the A* action",
            )
        for key, values in entry.grid.items():
            if key in entry.settings:
                raise _fail(path, f"algos[{i}]", f"{key!r} is both a setting and a grid parameter")
            for value in values:  # validate every grid value once, with a clear source
                _make_config(
                    path,
                    f"algos[{i}] ({entry.algo}) grid {key}={value!r}",
                    entry.algo,
                    {**study.settings, **entry.settings, key: value},
                    episodes,
                )
        _make_config(
            path, f"algos[{i}] ({entry.algo})", entry.algo, {**study.settings, **entry.settings}, episodes
        )
    runs = len(study.mazes) * sum(
        len(e.seeds or study.seeds) * math.prod(len(v) for v in e.grid.values()) for e in study.algos
    )
    if runs > MAX_RUNS:
        raise _fail(path, "", f"expands to {runs} runs; the limit is {MAX_RUNS}")
    cells = [
        (e.algo, tuple(sorted((k, json.dumps(v)) for k, v in e.settings.items())), tuple(e.grid))
        for e in study.algos
    ]
    if len(set(cells)) != len(cells):
        raise _fail(path, "algos", "lists the same algorithm twice with the same settings")
    return study


def _make_config(path: Path, where: str, algo: str, settings: dict[str, Any], episodes: int) -> AgentConfig:
    try:
        return AgentConfig.for_algo(algo, **{**settings, "episodes": episodes})
    except AgentError as exc:
        message = str(exc)
        if message.startswith("config: "):
            message = message[len("config: ") :]
        raise _fail(path, where, message) from None


def _grid_points(grid: dict[str, list[Any]]) -> list[dict[str, Any]]:
    points: list[dict[str, Any]] = [{}]
    for key, values in grid.items():
        points = [{**point, key: value} for point in points for value in values]
    return points


#: the longest run folder name (a maze name alone is at most 80 characters of it)
RUN_NAME_LIMIT = 160


def run_folder_name(maze_name: str, algo: str, params: dict[str, Any], seed: int) -> str:
    """``<maze>__<algo>[__p=0.25]__s<seed>``: each part, and the whole, one safe bounded
    file name (``sim.names.safe_component``), whatever the maze file or the grid holds."""
    parts = (
        [maze_name, algo]
        + [f"{PARAM_TAGS.get(k, k)}={format_value(v)}" for k, v in params.items()]
        + [f"s{seed}"]
    )
    return safe_component("__".join(safe_component(part, "_") for part in parts), limit=RUN_NAME_LIMIT)


def expand(study: Study, out_dir: str | os.PathLike) -> list[PlannedRun]:
    """The study's runs in grid order: maze, then algorithm, then params, then seed."""
    out_dir = Path(out_dir)
    runs: list[PlannedRun] = []
    seen: set[str] = set()
    previous: dict[tuple[int, str, int], str] = {}  # (algo entry, cell, seed) -> the chain's last run
    for stage, (maze_path, maze) in enumerate(study.mazes):
        for i, entry in enumerate(study.algos):
            for params in _grid_points(entry.grid):
                settings = {**study.settings, **entry.settings, **params}
                config = _make_config(study.path, f"algos[{i}]", entry.algo, settings, study.episodes)
                for seed in entry.seeds or study.seeds:
                    name = run_folder_name(maze.name, entry.algo, params, seed)
                    if name in seen:
                        raise _fail(
                            study.path,
                            "algos",
                            f"two runs would share the folder {name!r}; give the algorithm's variants different grid values",
                        )
                    seen.add(name)
                    chain = (i, json.dumps(params, sort_keys=True), seed)
                    runs.append(
                        PlannedRun(
                            name,
                            maze,
                            maze_path,
                            entry.algo,
                            dict(params),
                            seed,
                            config,
                            study.test_episodes,
                            out_dir / "runs" / name,
                            stage=stage,
                            started_from=previous.get(chain) if study.protocol == "sequential" else None,
                        )
                    )
                    previous[chain] = name
    return runs


# ---------------------------------------------------------------------------- packing


@dataclass
class Job:
    """The unit of work a backend runs: one stacked DQN batch or one SB3 run."""

    index: int
    kind: str
    """'dqn' (a stacked batch) or 'sb3'."""
    runs: list[PlannedRun]
    cost: float = 0.0
    """Rough seconds, only to start the longest jobs first."""
    chain: bool = False
    """The sequential protocol: ``runs`` are one stage (maze) of a chain's seeds."""
    after: int | None = None
    """The sequential protocol: the job of the chain's previous stage (this one starts from it)."""
    then: int | None = None
    """The sequential protocol: the job of the chain's next stage."""

    @property
    def algos(self) -> list[str]:
        """Algorithms in the job (one, as packed)."""
        return sorted({r.algo for r in self.runs})


def _stack_key(run: PlannedRun) -> tuple:
    # onehot observations are as long as the maze has cells: only same-sized mazes share a stack
    shape = run.maze.shape if run.config.obs == "onehot" else None
    return (run.algo, shape) + tuple(getattr(run.config, name) for name in SHARED_SETTINGS)


def _estimate(kind: str, runs: list[PlannedRun]) -> float:
    steps = max(r.config.episodes * min(_STEPS_GUESS.get(r.algo, 10.0), r.config.max_steps) for r in runs)
    return steps * _STEP_COST[kind] * (1.0 + 0.1 * (len(runs) - 1))


def pack_chains(runs: list[PlannedRun], stack: int = DEFAULT_STACK) -> list[Job]:
    """The sequential protocol's jobs: a chain is one algorithm cell's batch of at most
    ``stack`` seeds (DQN family; one seed for SB3) going through the mazes in order, and each of
    its stages is a job that starts after the one before (``after`` / ``then``). A stage's cost
    is what is left of its chain, so the longest chains start first."""
    if stack < 1:
        raise AgentError(f"stack must be at least 1, got {stack}")
    chains: dict[tuple, list[PlannedRun]] = {}
    for run in runs:  # expand() lists them maze by maze, so each chain is in stage order
        chains.setdefault((run.algo, run.cell, run.seed), []).append(run)
    groups: dict[tuple, list[list[PlannedRun]]] = {}
    for (algo, cell, seed), chain in chains.items():
        groups.setdefault((algo, cell, seed) if algo not in DQN_ALGOS else (algo, cell), []).append(chain)
    batches: list[tuple[str, list[list[PlannedRun]]]] = []
    for members in groups.values():
        kind = "dqn" if members[0][0].algo in DQN_ALGOS else "sb3"
        size = stack if kind == "dqn" else 1
        count = math.ceil(len(members) / size)
        for c in range(count):
            batches.append((kind, members[c * len(members) // count : (c + 1) * len(members) // count]))
    stage_costs = [
        [_estimate(kind, [chain[stage] for chain in batch]) for stage in range(len(batch[0]))]
        for kind, batch in batches
    ]
    order = sorted(range(len(batches)), key=lambda b: (-sum(stage_costs[b]), b))
    jobs: list[Job] = []
    for b in order:
        kind, batch = batches[b]
        for stage in range(len(batch[0])):
            index = len(jobs)
            jobs.append(
                Job(
                    index,
                    kind,
                    [chain[stage] for chain in batch],
                    sum(stage_costs[b][stage:]),
                    chain=True,
                    after=index - 1 if stage else None,
                    then=index + 1 if stage + 1 < len(batch[0]) else None,
                )
            )
    return jobs


def pack(runs: list[PlannedRun], stack: int = DEFAULT_STACK) -> list[Job]:
    """Cut the runs into jobs: stackable DQN-family runs in balanced batches of at most
    ``stack``, SB3 runs one per job; longest estimated jobs first (then grid order). Runs of
    the sequential protocol go by chains (``pack_chains``)."""
    if any(run.started_from for run in runs):
        return pack_chains(runs, stack)
    if stack < 1:
        raise AgentError(f"stack must be at least 1, got {stack}")
    groups: dict[tuple, list[PlannedRun]] = {}
    jobs: list[tuple[str, list[PlannedRun]]] = []
    for run in runs:
        if run.algo in DQN_ALGOS:
            groups.setdefault(_stack_key(run), []).append(run)
        elif run.algo in SB3_ALGOS:
            jobs.append(("sb3", [run]))
        else:  # pragma: no cover - AgentConfig refuses other algorithms
            raise AgentError(f"cannot run algorithm {run.algo!r}")
    dqn_jobs: list[tuple[str, list[PlannedRun]]] = []
    for members in groups.values():
        count = math.ceil(len(members) / stack)
        for c in range(count):
            dqn_jobs.append(("dqn", members[c * len(members) // count : (c + 1) * len(members) // count]))
    ordered = dqn_jobs + jobs
    costed = [(kind, members, _estimate(kind, members)) for kind, members in ordered]
    order = sorted(range(len(costed)), key=lambda i: (-costed[i][2], i))
    return [Job(n, costed[i][0], costed[i][1], costed[i][2]) for n, i in enumerate(order)]


# ---------------------------------------------------------------------------- resuming


def run_is_finished(run: PlannedRun) -> bool:
    """True when the run's folder holds a valid ``test.json`` for exactly this run: the same
    settings and seed, and the same maze content (an edited grid under the same name is a
    new run), checked against the fingerprint ``run.yaml`` records when it has one.

    ``run.yaml`` is read with the project's safe reader: a damaged or hostile one (``!!int``,
    ``!!bool maybe``, deep nesting) makes the run unfinished, never an exception."""
    from agents.runs.folder import run_fingerprint

    folder = run.out_dir
    try:
        test = json.loads(read_input_bytes(folder / "test.json", 64 << 20))
        meta = safe_load(read_input_bytes(folder / "run.yaml", 4 << 20).decode("utf-8"))
    except (OSError, ValueError, yaml.YAMLError, UnicodeDecodeError, RecursionError):
        return False
    if not isinstance(test, dict) or not all(k in test for k in SUMMARY_KEYS):
        return False
    if (test.get("algo"), test.get("maze"), test.get("seed"), test.get("episodes")) != (
        run.algo,
        run.maze.name,
        run.seed,
        run.test_episodes,
    ):
        return False
    if (
        not isinstance(meta, dict)
        or meta.get("config") != run.config.to_dict()
        or meta.get("seed") != run.seed
        or meta.get("started_from") != run.started_from
    ):
        return False
    recorded = meta.get("fingerprint")  # runs written before fingerprints have none
    if recorded is not None and recorded != run_fingerprint(run.maze, run.config, run.seed):
        return False
    try:
        if Maze.from_dict(meta.get("maze"), source=str(folder / "run.yaml")) != run.maze:
            return False
    except (MazeError, RecursionError, TypeError, ValueError):
        return False
    return all(
        (folder / name).is_file() for name in ("model.pt", "metrics.csv", "train.json", "test_episodes.json")
    )


# ---------------------------------------------------------------------------- the job


def schedule(jobs: list[Job], finished: set[str] | frozenset[str]) -> tuple[list[Job], set[int]]:
    """(the jobs to start now, the indices of the jobs to start when the one before them ends).

    A job is to do when one of its runs is not finished. A chain resumes at its first stage
    that is not finished, and every later stage of it is trained again after it (each depends
    on the ones before), finished or not."""
    ready, waiting = [], set()
    for job in jobs:
        if job.chain and job.after is not None:
            continue  # reached from the chain's first stage below
        if not job.chain:
            if any(r.name not in finished for r in job.runs):
                ready.append(job)
            continue
        stage = job
        while stage is not None and all(r.name in finished for r in stage.runs):
            stage = jobs[stage.then] if stage.then is not None else None
        if stage is None:
            continue
        ready.append(stage)
        while stage.then is not None:
            stage = jobs[stage.then]
            waiting.add(stage.index)
    ready.sort(key=lambda job: (-job.cost, job.index))
    return ready, waiting


def job_payload(job: Job, skip: set[str] | frozenset[str] = frozenset()) -> dict[str, Any]:
    """Plain data for a worker (no paths of this machine inside); runs named in ``skip`` (the
    finished ones) are left out. A run of the sequential protocol carries the files it starts
    from (``start``: its previous run's ``carry.pt``, or ``model.pt``, read now) and whether it
    hands on in turn (``keep_carry``)."""
    items = []
    for r in job.runs:
        if r.name in skip:
            continue
        item = {
            "name": r.name,
            "maze": r.maze.to_dict(),
            "config": r.config.to_dict(),
            "seed": r.seed,
            "test_episodes": r.test_episodes,
        }
        if r.started_from:
            before = r.out_dir.parent / r.started_from
            name = "carry.pt" if (before / "carry.pt").is_file() else "model.pt"
            item["start"] = {
                "from": r.started_from,
                "name": name,
                "bytes": read_input_bytes(before / name, 1 << 30),
            }
        if job.then is not None:
            item["keep_carry"] = True
        items.append(item)
    return {"job": job.index, "kind": job.kind, "runs": items}


class _EpisodeReporter:
    """Training progress of a job for the driver's bar: ``(job, {run: episodes done})`` put
    on ``queue`` at most every ``interval`` seconds (never changes what is trained)."""

    def __init__(self, queue: Any, job: int, names: list[str], interval: float = 1.0):
        self.queue, self.job, self.names, self.interval = queue, job, names, interval
        self.done = [0] * len(names)
        self.last = time.perf_counter()

    def __call__(self, index: int, _record: dict[str, Any]) -> None:
        self.done[index] += 1
        now = time.perf_counter()
        if now - self.last >= self.interval:
            self.last = now
            self.flush()

    def flush(self) -> None:
        try:
            self.queue.put((self.job, dict(zip(self.names, self.done))))
        except Exception:  # the bar is decoration: a closed queue must not fail the job
            pass


#: a job's scratch folder in the temp folder: ``ddqna-job-<worker pid>-<random>``
SCRATCH_PREFIX = "ddqna-job-"


def remove_scratch(pids: list[int]) -> None:
    """Delete the scratch folders of these (stopped) worker processes: a worker terminated
    mid-job never reaches its own clean-up."""
    root = Path(tempfile.gettempdir())
    for pid in pids:
        for folder in root.glob(f"{SCRATCH_PREFIX}{int(pid)}-*"):
            shutil.rmtree(folder, ignore_errors=True)


def execute_job(payload: dict[str, Any], progress_queue: Any = None) -> dict[str, Any]:
    """Train and test one job in a scratch folder; return every run folder's files as bytes.

    Runs in a worker process or a Ray task; uses one torch thread (the networks are tiny and
    the workers already use every core). With ``progress_queue`` (anything with ``put``),
    training progress is reported to the driver about once a second.
    """
    started = time.perf_counter()

    from agents.runs.jobs import RunSpec, run_jobs
    from agents.threads import inherited_threads, use_threads

    use_threads(inherited_threads())
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot  # noqa: F401  (the run plots need it; time it as start-up)

    if payload["kind"] == "sb3":
        import agents.baselines.sb3  # noqa: F401
    import_seconds = time.perf_counter() - started  # only the first job of a worker pays it
    scratch = Path(tempfile.mkdtemp(prefix=f"{SCRATCH_PREFIX}{os.getpid()}-"))
    try:
        specs = []
        for item in payload["runs"]:
            maze = Maze.from_dict(item["maze"], source=f"job {payload['job']}: maze")
            config = AgentConfig.from_dict(item["config"], source=f"job {payload['job']}: config")
            specs.append(
                RunSpec(
                    maze=maze,
                    config=config,
                    seed=int(item["seed"]),
                    out_dir=scratch / item["name"],
                    test_episodes=int(item["test_episodes"]),
                )
            )
        reporter = (
            _EpisodeReporter(progress_queue, payload["job"], [item["name"] for item in payload["runs"]])
            if progress_queue is not None
            else None
        )
        _starts(payload, specs, scratch)
        summaries = run_jobs(specs, reporter)
        runs: dict[str, dict[str, bytes]] = {}
        train_seconds: dict[str, float] = {}
        for spec, item in zip(specs, payload["runs"]):
            files = {}
            for file in sorted(spec.out_dir.rglob("*")):
                if file.is_file():
                    files[file.relative_to(spec.out_dir).as_posix()] = file.read_bytes()
            runs[item["name"]] = files
            try:
                train_seconds[item["name"]] = float(json.loads(files["train.json"])["wall_seconds"])
            except (KeyError, ValueError, TypeError):
                train_seconds[item["name"]] = 0.0
        return {
            "job": payload["job"],
            "kind": payload["kind"],
            "runs": runs,
            "summaries": summaries,
            "seconds": time.perf_counter() - started,
            "train_seconds": train_seconds,
            "import_seconds": import_seconds,
            "pid": os.getpid(),
            "host": socket.gethostname(),
        }
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


def _starts(payload: dict[str, Any], specs: list, scratch: Path) -> None:
    """Sequential-protocol runs of a payload start from the files it carries (``job_payload``)."""
    from agents.runs.jobs import start_from_folder

    for spec, item in zip(specs, payload["runs"]):
        spec.keep_carry = bool(item.get("keep_carry"))
        start = item.get("start")
        if start:
            folder = scratch / "start" / str(start["from"])
            folder.mkdir(parents=True)
            (folder / start["name"]).write_bytes(start["bytes"])
            start_from_folder(spec, folder, str(start["from"]))


def write_run_files(folder: Path, files: dict[str, bytes]) -> None:
    """Write a run folder returned by a job: any old ``test.json`` goes first, the new one last."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "test.json").unlink(missing_ok=True)
    last = ("test_episodes.json", "test.json")
    for rel in sorted(files, key=lambda r: (r in last, last.index(r) if r in last else 0, r)):
        target = folder / rel
        if not target.resolve().is_relative_to(folder.resolve()):
            raise AgentError(f"job returned a file outside its run folder: {rel!r}")
        target.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_bytes(target, files[rel])


# ---------------------------------------------------------------------------- backends


ResultFn = Callable[[dict[str, Any]], list[dict[str, Any]]]
"""Called with each finished job's result; returns the payloads of the jobs it unblocks."""
ErrorFn = Callable[[int, str], None]
ProgressSink = Callable[[int, dict[str, int]], None]
"""``progress(job, {run name: training episodes done})``."""


class _CallQueue:
    """A ``put`` that calls the driver's progress sink directly (jobs run in this process)."""

    def __init__(self, sink: ProgressSink):
        self.sink = sink

    def put(self, item: tuple[int, dict[str, int]]) -> None:
        self.sink(*item)


def _drain(queue: Any, sink: ProgressSink | None) -> None:
    if queue is None or sink is None:
        return
    import queue as queue_module

    while True:
        try:
            item = queue.get_nowait()
        except (queue_module.Empty, EOFError, OSError, BrokenPipeError):
            return
        except Exception:  # ray.util.queue.Empty and friends
            return
        sink(*item)


def ignore_sigint() -> None:
    """Worker and manager processes ignore Ctrl+C: the terminal sends it to the whole process
    group, and the driver alone decides (it stops the workers and says so in one line)."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if hasattr(signal, "pthread_sigmask"):  # started with SIGINT blocked (interrupts.sigint_blocked)
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})


def default_workers() -> int:
    """All cores."""
    return max(1, os.cpu_count() or 1)


def run_local(
    payloads: list[dict[str, Any]],
    workers: int,
    on_result: ResultFn,
    on_error: ErrorFn,
    on_progress: ProgressSink | None = None,
) -> None:
    """Run the jobs in ``workers`` spawned processes (in this process when ``workers`` is 1)."""
    if workers <= 1:
        from agents.runs import interrupts

        interrupts.forget_signals()
        queued = list(payloads)
        while queued:
            payload = queued.pop(0)
            try:
                result = execute_job(payload, _CallQueue(on_progress) if on_progress else None)
            except Exception:  # a bug in one job must not cost the rest of the study
                interrupts.raise_if_signalled()  # ... but a Ctrl+C some library wrapped is not a bug
                on_error(payload["job"], traceback.format_exc())
                continue
            queued += (
                on_result(result) or []
            )  # a finished job is kept even when a Ctrl+C came at its very end
            interrupts.raise_if_signalled()
        return
    import multiprocessing
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
    from multiprocessing.managers import SyncManager

    from agents.runs import interrupts

    context = multiprocessing.get_context("spawn")
    manager = None
    pool = None
    try:
        # every worker starts with Ctrl+C held back until it ignores it: one importing torch
        # printed a KeyboardInterrupt traceback
        with interrupts.sigint_blocked():
            if on_progress:
                manager = SyncManager(ctx=context)
                manager.start(ignore_sigint)
            queue = manager.Queue() if manager else None
            # as many workers as asked: a chain's later stages arrive while the first ones run
            pool = ProcessPoolExecutor(max_workers=workers, mp_context=context, initializer=ignore_sigint)
            futures = {pool.submit(execute_job, payload, queue): payload["job"] for payload in payloads}
        pending = set(futures)
        while pending:
            done, pending = wait(pending, timeout=0.5, return_when=FIRST_COMPLETED)
            _drain(queue, on_progress)
            for future in done:
                try:
                    result = future.result()
                except Exception:
                    on_error(futures[future], traceback.format_exc())
                    continue
                for follow in on_result(result) or []:  # a chain's next stage
                    future = pool.submit(execute_job, follow, queue)
                    futures[future] = follow["job"]
                    pending.add(future)
    except BaseException:
        if pool is None:
            raise
        # shutdown() sets _processes to None, so take the list first (it was an AttributeError)
        workers_started = list((getattr(pool, "_processes", None) or {}).values())
        pool.shutdown(wait=False, cancel_futures=True)
        for process in workers_started:
            process.terminate()  # our own workers only
        for process in workers_started:
            process.join(timeout=5)
        remove_scratch([process.pid for process in workers_started])
        raise
    finally:
        if manager is not None:
            manager.shutdown()
    # the workers take a few seconds to exit; let them while the driver writes the report
    # (the interpreter still joins them before it exits)
    pool.shutdown(wait=False)


def ray_runtime_env(address: str | None) -> dict[str, Any]:
    """What Ray workers need to import this project: PYTHONPATH locally, the packages shipped
    to a remote cluster (whose nodes must have the requirements installed)."""
    env_vars = {"RAY_USAGE_STATS_ENABLED": "0", "OMP_NUM_THREADS": "1"}
    if address is None:
        path = os.pathsep.join(
            [str(ROOT)] + ([os.environ["PYTHONPATH"]] if os.environ.get("PYTHONPATH") else [])
        )
        return {"env_vars": {**env_vars, "PYTHONPATH": path}}
    return {"env_vars": env_vars, "py_modules": [str(ROOT / "agents"), str(ROOT / "sim")]}


def check_ray_address(address: str, timeout: float = 5.0) -> None:
    """Fail fast with ``AgentError`` when ``host:port`` (or ``ray://host:port``) does not answer;
    ``ray.init`` would otherwise keep retrying for minutes. ``auto`` is left to Ray."""
    if address == "auto":
        return
    target = address.split("://", 1)[-1]
    host, sep, port = target.rpartition(":")
    if not sep or not port.isdigit():
        raise AgentError(
            f"--ray-address {address!r}: use HOST:PORT (the head node's GCS port, usually 6379), ray://HOST:PORT or auto"
        )
    try:
        socket.create_connection((host.strip("[]"), int(port)), timeout=timeout).close()
    except OSError as exc:
        raise AgentError(
            f"cannot start Ray at {address}: nothing answers there ({exc.strerror or exc}); is the head node running (ray start --head)?"
        ) from None


def run_ray(
    payloads: list[dict[str, Any]],
    workers: int,
    address: str | None,
    on_result: ResultFn,
    on_error: ErrorFn,
    on_progress: ProgressSink | None = None,
) -> None:
    """Submit the jobs as Ray tasks to ``address``, or to a local Ray with ``workers`` CPUs."""
    from agents.runs import interrupts

    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    try:
        import ray
    except ImportError:
        raise AgentError("the ray backend needs the 'ray' package: pip install 'ray[default]'") from None
    started_here = not ray.is_initialized()
    if started_here:
        if address:
            check_ray_address(address)
        try:
            if address:
                ray.init(address=address, log_to_driver=False, runtime_env=ray_runtime_env(address))
            else:
                ray.init(
                    num_cpus=workers,
                    include_dashboard=False,
                    log_to_driver=False,
                    runtime_env=ray_runtime_env(None),
                )
        except (ConnectionError, ValueError, RuntimeError) as exc:
            where = f"at {address}" if address else "locally"
            raise AgentError(
                f"cannot start Ray {where}: {str(exc).strip().splitlines()[0][:200] if str(exc).strip() else type(exc).__name__}"
            ) from None
        # ray.init replaces the SIGTERM handler (and its core worker SIGINT's): ours say what
        # was kept and how to go on
        interrupts.install_handlers()
    refs: dict[Any, int] = {}
    try:
        queue = None
        if on_progress is not None:
            from ray.util.queue import Queue

            queue = Queue(actor_options={"num_cpus": 0})
        task = ray.remote(num_cpus=1, max_retries=1)(execute_job)
        refs = {task.remote(payload, queue): payload["job"] for payload in payloads}
        pending = list(refs)
        while pending:
            done, pending = ray.wait(pending, num_returns=1, timeout=0.5)
            _drain(queue, on_progress)
            for ref in done:
                try:
                    result = ray.get(ref)
                except Exception:
                    on_error(refs[ref], traceback.format_exc())
                    continue
                for follow in on_result(result) or []:  # a chain's next stage
                    ref = task.remote(follow, queue)
                    refs[ref] = follow["job"]
                    pending.append(ref)
    except BaseException:
        for ref in refs:
            try:
                ray.cancel(ref, force=True)
            except Exception:
                pass
        raise
    finally:
        if started_here:
            with interrupts.deferred():  # a second Ctrl+C must not leave Ray's processes running
                ray.shutdown()


# ---------------------------------------------------------------------------- the runner


@dataclass
class StudyOutcome:
    """What ``run_study`` did."""

    runs: list[PlannedRun]
    jobs: list[Job]
    done: int
    skipped: int
    failures: list[tuple[int, str]]
    wall_seconds: float
    study_json: Path


def _read_study_json(path: Path) -> dict[str, Any]:
    try:
        data = json.loads(read_input_bytes(path, 64 << 20))
        return data if isinstance(data, dict) and data.get("format") == STUDY_FORMAT else {}
    except (OSError, ValueError):
        return {}


def time_split(job_records: list[dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """Worker seconds per algorithm over every job executed, in every session (shares sum to 1)."""
    split: dict[str, dict[str, Any]] = {}
    for record in job_records:
        algo = "+".join(record["algos"])
        entry = split.setdefault(
            algo, {"jobs": 0, "runs": 0, "job_seconds": 0.0, "train_seconds": 0.0, "import_seconds": 0.0}
        )
        entry["jobs"] += 1
        entry["runs"] += len(record["written"])
        entry["job_seconds"] += record["seconds"]
        entry["train_seconds"] += record["train_seconds"]
        entry["import_seconds"] += record.get("import_seconds", 0.0)
    total = sum(e["job_seconds"] for e in split.values()) or 1.0
    for entry in split.values():
        # the rest of a job's time: testing, plots, files
        entry["test_and_files_seconds"] = max(
            0.0, entry["job_seconds"] - entry["train_seconds"] - entry["import_seconds"]
        )
        entry["share"] = entry["job_seconds"] / total
    return dict(sorted(split.items(), key=lambda kv: -kv[1]["job_seconds"]))


def run_study(
    study: Study,
    out_dir: str | os.PathLike,
    *,
    workers: int | None = None,
    backend: str = "local",
    ray_address: str | None = None,
    progress: bool = True,
    log: Callable[[str], None] | None = None,
    only_algos: set[str] | None = None,
) -> StudyOutcome:
    """Run every unfinished run of ``study`` into ``out_dir``; record ``study.json``.

    ``only_algos``: train only the jobs of these algorithms now (an empty set trains nothing,
    for a report of what has finished); the others wait for a later call."""
    if backend not in ("local", "ray"):
        raise AgentError(f"unknown backend {backend!r}; use local or ray")
    if workers is not None and (not isinstance(workers, int) or workers < 1):
        raise AgentError(f"--workers must be at least 1, got {workers}")
    if ray_address and backend != "ray":
        raise AgentError("--ray-address needs --backend ray")
    workers = workers or default_workers()
    log = log or (lambda message: print(message, file=sys.stderr))
    out_dir = Path(out_dir)
    (out_dir / "runs").mkdir(parents=True, exist_ok=True)
    runs = study.expand(out_dir)
    jobs = pack(runs, study.stack)
    from agents.learning.memory import check_training_memory

    for job in jobs:  # refuse settings that cannot fit before any job starts
        check_training_memory(
            [r.config for r in job.runs],
            where=f"{study.path}: job {job.index} ({job.runs[0].name} ...)",
            shapes=[r.maze.shape for r in job.runs],
        )
    finished = {r.name for r in runs if run_is_finished(r)}
    ready, waiting = schedule(jobs, finished)
    if only_algos is not None:
        ready = [job for job in ready if set(job.algos) <= only_algos]
        waiting = {i for i in waiting if set(jobs[i].algos) <= only_algos}
    todo = ready + [job for job in jobs if job.index in waiting]
    pending_runs = sum(1 for job in todo for r in job.runs if r.name not in finished or job.index in waiting)
    by_index = {job.index: job for job in jobs}

    study_path = out_dir / "study.json"
    state = _read_study_json(study_path)
    sessions = state.get("sessions", [])
    session = {
        "started": time.strftime("%Y-%m-%dT%H:%M:%S"),
        "finished": None,
        "backend": backend,
        "workers": workers,
        "ray_address": ray_address,
        "runs_skipped": len(finished),
        "runs_done": 0,
        "jobs_done": 0,
        "wall_seconds": 0.0,
        "failures": 0,
    }
    sessions.append(session)
    job_records: list[dict[str, Any]] = state.get("jobs", [])
    started = time.perf_counter()

    def save(complete: bool) -> None:
        session["wall_seconds"] = time.perf_counter() - started
        data = {
            "format": STUDY_FORMAT,
            "name": study.name,
            "config": str(study.path),
            "config_sha256": study.sha256,
            "runs_total": len(runs),
            "runs_finished": len(finished),
            "complete": complete,
            "stack": study.stack,
            "batches": sum(1 for j in jobs if j.kind == "dqn"),
            "sb3_jobs": sum(1 for j in jobs if j.kind == "sb3"),
            "wall_seconds": sum(s["wall_seconds"] for s in sessions),
            "per_algo": time_split(job_records),
            "sessions": sessions,
            "jobs": job_records,
        }
        from agents.runs.folder import write_json

        write_json(study_path, data)

    kinds = {"dqn": sum(1 for j in todo if j.kind == "dqn"), "sb3": sum(1 for j in todo if j.kind == "sb3")}
    log(
        f"{printable(study.name)}: {len(runs)} runs, {len(finished)} already finished; {pending_runs} to do in "
        f"{len(todo)} jobs ({kinds['dqn']} stacked DQN batch{'es' if kinds['dqn'] != 1 else ''} of <= {study.stack}, "
        f"{kinds['sb3']} SB3 run{'s' if kinds['sb3'] != 1 else ''}) "
        f"on {backend} with {workers} worker{'s' if workers != 1 else ''}"
    )
    failures: list[tuple[int, str]] = []
    bar = None
    if progress and pending_runs:
        from tqdm import tqdm

        bar = tqdm(
            total=pending_runs,
            desc=printable(study.name),
            unit="run",
            dynamic_ncols=True,
            file=sys.stderr,
            bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.1f}/{total_fmt} runs [{elapsed}<{remaining}{postfix}]",
        )
    save(False)
    #: fraction of its training episodes each unfinished run has done (the bar counts it)
    partial: dict[str, float] = {}
    episodes_of = {r.name: r.config.episodes for r in runs}

    def on_progress(_job: int, done: dict[str, int]) -> None:
        if bar is None:
            return
        delta = 0.0
        for name, count in done.items():
            if name in finished:
                continue
            # training is most of a run; the last 5 % is its test and files
            fraction = min(0.95, 0.95 * count / max(1, episodes_of[name]))
            delta += fraction - partial.get(name, 0.0)
            partial[name] = fraction
        if delta > 0:
            bar.update(delta)

    def on_result(result: dict[str, Any]) -> list[dict[str, Any]]:
        job = by_index[result["job"]]
        written = []
        for run in job.runs:
            if run.name not in result["runs"]:
                continue  # finished before this session: not in the job's payload
            write_run_files(run.out_dir, result["runs"][run.name])
            finished.add(run.name)
            written.append(run.name)
        session["runs_done"] += len(written)
        session["jobs_done"] += 1
        job_records.append(
            {
                "job": job.index,
                "kind": job.kind,
                "algos": job.algos,
                "runs": [r.name for r in job.runs],
                "written": written,
                "seconds": result["seconds"],
                "train_seconds": max(result["train_seconds"].values(), default=0.0),
                "import_seconds": result.get("import_seconds", 0.0),
                "host": result.get("host"),
                "pid": result.get("pid"),
                "session": len(sessions),
            }
        )
        save(False)
        if bar is not None:
            bar.update(sum(1.0 - partial.pop(name, 0.0) for name in written))
            bar.set_postfix_str(f"jobs {session['jobs_done']}/{len(todo)}", refresh=True)
        if job.then in waiting:  # the chain's next maze starts from what this one wrote
            waiting.discard(job.then)
            return [job_payload(by_index[job.then])]
        return []

    def on_error(index: int, text: str) -> None:
        failures.append((index, text))
        session["failures"] = len(failures)
        names = ", ".join(r.name for r in by_index[index].runs)
        log(f"job {index} ({names}) failed:\n{text.rstrip()}")

    payloads = [job_payload(job, finished) for job in ready]
    try:
        if payloads:
            if backend == "local":
                run_local(payloads, workers, on_result, on_error, on_progress if bar is not None else None)
            else:
                run_ray(
                    payloads,
                    workers,
                    ray_address,
                    on_result,
                    on_error,
                    on_progress if bar is not None else None,
                )
    finally:
        if bar is not None:
            bar.close()
        session["finished"] = time.strftime("%Y-%m-%dT%H:%M:%S")
        save(complete=len(finished) == len(runs))
    return StudyOutcome(
        runs,
        jobs,
        session["runs_done"],
        session["runs_skipped"],
        failures,
        session["wall_seconds"],
        study_path,
    )
