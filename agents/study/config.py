"""A study's config file: read, validated and parsed into a :class:`Study`.

Config (``format: ddqna-experiment/1`` is required, as in a maze file; unknown keys are refused)::

    name: paper                      # defaults to the file's stem
    description: Tables 6 and 7 ...
    mazes: [saves/mazes/paper/env-01.yaml, saves/mazes/paper/env-0[2-8].yaml]   # globs allowed
    algos: [a2c, ppo, ddqn, ddqn-star, {algo: ddqna, grid: {p: [0.25, 0.5]}}]
    seeds: 3                         # a count (0, 1, 2) or a list; default 3
    episodes: 2000                   # training episodes per run
    test_episodes: 100               # test episodes per run (>= 1)
    test_modes: [dropout]            # tests beside the greedy one (default none): dropout left on
    settings: {max_steps: 1000}      # AgentConfig overrides for every run
    grid: {p: [0.25, 0.5, 0.75]}     # parameter grid for every algorithm (``p`` = guidance_p)
    tables: [algorithms]             # report sections: algorithms, ablation-p, scalability, reward-shaping
    stack: 8                         # most DQN-family runs trained together in one stacked trainer
    protocol: independent            # or sequential (docs/algorithm.md, section 6)

Maze paths are resolved against the config's folder first, then the project root. Every
problem raises ``AgentError`` naming the file, the field and what to write instead.
"""

from __future__ import annotations

import glob
import hashlib
import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from agents.errors import AgentError
from agents.learning.algorithms import ALGORITHMS, algorithm, known
from agents.learning.config import AgentConfig
from infra.paths import data_root
from infra.yamlsafe import YamlFileError, read_yaml
from sim.maze import Maze, MazeError

EXPERIMENT_FORMAT = "ddqna-experiment/1"
ROOT = data_root()  # the project folder, or the installed copy's data folder (assets/, saves/mazes/)
#: the report's sections a config may ask for (``agents.study.report.sections``)
TABLES = ("algorithms", "ablation-p", "scalability", "reward-shaping")
#: the top-level keys of a config, in the order the docstring above explains them
KNOWN_KEYS = tuple(
    "format name description mazes algos seeds episodes test_episodes test_modes settings grid tables stack protocol".split()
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
MAX_CONFIG_BYTES = 1 << 20
#: short names accepted in ``grid`` and ``settings``
PARAM_ALIASES = {"p": "guidance_p"}
#: settings a study may not vary per run (they define the algorithm)
FORBIDDEN_PARAMS = ("algo", "reward")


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
    test_modes: list[str] = field(default_factory=list)
    """Tests after each run's greedy test: ``dropout`` (DQN-family runs trained with dropout)."""

    @property
    def algo_names(self) -> list[str]:
        """The study's algorithm names, each once, in config order."""
        return list(dict.fromkeys(entry.algo for entry in self.algos))


def config_error(path: Path, where: str, message: str) -> AgentError:
    """The one shape of a config problem: ``FILE: FIELD: what is wrong and what to write``."""
    return AgentError(f"{path}: {where}: {message}" if where else f"{path}: {message}")


def make_config(path: Path, where: str, algo: str, settings: dict[str, Any], episodes: int) -> AgentConfig:
    """``AgentConfig`` of one cell of the study; its refusal names the config file and field."""
    try:
        return AgentConfig.for_algo(algo, **{**settings, "episodes": episodes})
    except AgentError as exc:
        message = str(exc)
        if message.startswith("config: "):
            message = message[len("config: ") :]
        raise config_error(path, where, message) from None


def _canonical_param(path: Path, where: str, key: Any) -> str:
    if not isinstance(key, str):
        raise config_error(path, where, f"setting names must be text, got {key!r}")
    name = PARAM_ALIASES.get(key, key)
    known = [f for f in AgentConfig.__dataclass_fields__]
    if name not in known:
        raise config_error(
            path, where, f"unknown setting {key!r}; known settings are p (= guidance_p), {', '.join(known)}"
        )
    if name in FORBIDDEN_PARAMS:
        raise config_error(
            path,
            where,
            f"{key!r} cannot be set here: it is fixed by the algorithm (list the algorithms under 'algos')",
        )
    return name


def _settings(path: Path, where: str, data: Any) -> dict[str, Any]:
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise config_error(path, where, "must be a mapping of agent settings, e.g. {max_steps: 500}")
    out: dict[str, Any] = {}
    for key, value in data.items():
        name = _canonical_param(path, where, key)
        if name in out:
            raise config_error(path, where, f"{name!r} is given twice (p is guidance_p)")
        out[name] = value
    return out


def _grid_values(path: Path, where: str, key: str, values: Any) -> list[Any]:
    if not isinstance(values, list) or not values:
        raise config_error(path, where, f"{key!r} must be a non-empty list of values, got {values!r}")
    if not all(v is None or isinstance(v, (str, int, float)) for v in values):  # {0: 1} hashes badly below
        raise config_error(path, where, f"{key!r} values must be numbers, text or true/false, got {values!r}")
    if len({json.dumps(v, sort_keys=True, default=str) for v in values}) != len(values):
        raise config_error(path, where, f"{key!r} lists a value twice")
    return list(values)


def _grid(path: Path, where: str, data: Any) -> dict[str, list[Any]]:
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise config_error(path, where, "must map settings to lists of values, e.g. {p: [0.25, 0.5, 0.75]}")
    out: dict[str, list[Any]] = {}
    for key, values in data.items():
        name = _canonical_param(path, where, key)
        if name in out:
            raise config_error(path, where, f"{name!r} is given twice (p is guidance_p)")
        if name == "episodes":
            raise config_error(path, where, "episodes cannot be a grid parameter; write one study per budget")
        out[name] = _grid_values(path, where, key, values)
    return out


def _maze_files(path: Path, entry: Any) -> list[Path]:
    """The files one ``mazes`` entry names: a path or a glob, against the config's folder first."""
    if not isinstance(entry, str) or not entry.strip():
        raise config_error(path, "mazes", f"entries must be file paths, got {entry!r}")
    for base in (path.parent, ROOT):
        pattern = entry if os.path.isabs(entry) else str(base / entry)
        if glob.has_magic(entry):
            matches = [Path(p) for p in sorted(glob.glob(pattern))]
        else:  # os.path.isfile, not Path.is_file: that raised OSError for a too-long name
            matches = [Path(pattern)] if os.path.isfile(pattern) else []
        if matches:
            return matches
    raise config_error(path, "mazes", f"{entry!r} matches no file (looked in {path.parent} and {ROOT})")


def _resolve_mazes(path: Path, data: Any, sequential: bool = False) -> list[tuple[Path, Maze]]:
    """The study's mazes in order; a file named twice counts once, but in a ``sequential``
    study (one agent through the mazes in order) it is refused: its two stages would share
    one run folder."""
    if isinstance(data, str):
        data = [data]
    if not isinstance(data, list) or not data:
        raise config_error(
            path, "mazes", "must be a non-empty list of maze files, e.g. [saves/mazes/paper/env-01.yaml]"
        )
    mazes: list[tuple[Path, Maze]] = []
    names: dict[str, Path] = {}
    for maze_path in [found for entry in data for found in _maze_files(path, entry)]:
        try:
            maze = Maze.load(maze_path)
        except MazeError as exc:
            raise AgentError(f"{path}: mazes: {exc}") from None
        if maze.name in names:
            if names[maze.name].resolve() == maze_path.resolve():
                if sequential:
                    raise config_error(
                        path,
                        "mazes",
                        f"{maze.name!r} ({maze_path}) is listed twice; a sequential study trains each maze once, so keep one",
                    )
                continue
            raise config_error(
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
        raise config_error(path, "algos", f"must be a non-empty list of algorithms ({', '.join(ALGORITHMS)})")
    out: list[AlgoEntry] = []
    for i, entry in enumerate(data):
        where = f"algos[{i}]"
        if isinstance(entry, str):
            entry = {"algo": entry}
        if not isinstance(entry, dict):
            raise config_error(
                path, where, "must be an algorithm name or a mapping {algo: NAME, grid: ..., settings: ...}"
            )
        unknown = [k for k in entry if k not in ALGO_KEYS]
        if unknown:
            raise config_error(
                path, where, f"unknown key {unknown[0]!r}; known keys are {', '.join(ALGO_KEYS)}"
            )
        algo = entry.get("algo")
        if not known(algo):
            raise config_error(path, where, f"unknown algorithm {algo!r}; use one of {', '.join(ALGORITHMS)}")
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
            raise config_error(path, where, f"a seed count must be in [1, 1000], got {data}")
        return list(range(data))
    if (
        isinstance(data, list)
        and data
        and all(isinstance(s, int) and not isinstance(s, bool) and s >= 0 for s in data)
    ):
        if len(set(data)) != len(data):
            raise config_error(path, where, "lists a seed twice")
        return list(data)
    raise config_error(
        path, where, f"must be a count (e.g. 3) or a list of non-negative integers, got {data!r}"
    )


def _int(path: Path, key: str, value: Any, default: int, low: int, high: int) -> int:
    if value is None:
        return default
    if not isinstance(value, int) or isinstance(value, bool) or not low <= value <= high:
        raise config_error(path, key, f"must be an integer in [{low}, {high}], got {value!r}")
    return value


def _read_mapping(path: Path) -> tuple[dict[str, Any], bytes]:
    """The config file as a mapping with only known keys, and its bytes (for the fingerprint)."""
    try:
        data, raw = read_yaml(path, MAX_CONFIG_BYTES, "an experiment config")
    except YamlFileError as exc:
        hint = "; quote values holding [ ] or { }, e.g. globs" if exc.kind == "yaml" else ""
        raise AgentError(f"{exc}{hint}") from None
    if not isinstance(data, dict):
        raise AgentError(f"{path}: must be a mapping with at least 'mazes' and 'algos'")
    unknown = [k for k in data if k not in KNOWN_KEYS]
    if unknown:
        raise AgentError(f"{path}: unknown key {unknown[0]!r}; known keys are {', '.join(KNOWN_KEYS)}")
    if "format" not in data:  # as in a maze file: a file that does not say what it is is not read
        raise config_error(path, "format", f"is missing; add `format: {EXPERIMENT_FORMAT}` as the first line")
    fmt = data["format"]
    if fmt != EXPERIMENT_FORMAT:
        raise config_error(path, "format", f"is {fmt!r}; this program reads {EXPERIMENT_FORMAT!r}")
    for key in ("mazes", "algos"):
        if key not in data:
            raise config_error(path, "", f"{key!r} is missing")
    return data, raw


def _text(path: Path, data: dict[str, Any], key: str, default: str, *, empty: bool) -> str:
    value = data.get(key, default)
    if not isinstance(value, str) or (not empty and not value.strip()):
        raise config_error(path, key, f"must be text, got {value!r}" if not empty else "must be text")
    return value.strip()


def _choices(
    path: Path, data: dict[str, Any], key: str, default: list[str], allowed: tuple[str, ...], what: str
) -> list[str]:
    """A key listing names among ``allowed`` (one name alone is a list of one), each once."""
    chosen = data.get(key, default)
    if isinstance(chosen, str):
        chosen = [chosen]
    if not isinstance(chosen, list) or not all(c in allowed for c in chosen):
        raise config_error(path, key, f"must list {what} among {', '.join(allowed)}, got {chosen!r}")
    return list(dict.fromkeys(chosen))


def _tables(path: Path, data: dict[str, Any]) -> list[str]:
    return _choices(path, data, "tables", ["algorithms"], TABLES, "report sections")


#: the tests a study may add after the greedy one (the SB3 baselines' sampled test always runs)
STUDY_TEST_MODES = ("dropout",)


def _test_modes(path: Path, data: dict[str, Any]) -> list[str]:
    return _choices(path, data, "test_modes", [], STUDY_TEST_MODES, "test modes")


def load_study(path: str | os.PathLike) -> Study:
    """Read and validate an experiment config; every problem raises ``AgentError`` naming it."""
    path = Path(path)
    data, raw = _read_mapping(path)
    name = _text(path, data, "name", path.stem, empty=False)
    description = _text(path, data, "description", "", empty=True)
    tables = _tables(path, data)
    settings = _settings(path, "settings", data.get("settings"))
    if "episodes" in settings and "episodes" in data:
        raise config_error(path, "settings", "episodes is set both here and at the top level; keep one")
    episodes = _int(
        path, "episodes", data.get("episodes", settings.pop("episodes", None)), 2000, 1, 1_000_000
    )
    test_episodes = _int(path, "test_episodes", data.get("test_episodes"), 100, 1, 100_000)
    stack = _int(path, "stack", data.get("stack"), DEFAULT_STACK, 1, MAX_STACK)
    protocol = data.get("protocol", "independent")
    if protocol not in PROTOCOLS:
        raise config_error(path, "protocol", f"must be one of {', '.join(PROTOCOLS)}, got {protocol!r}")
    study = Study(
        path=path,
        name=name,
        description=description,
        mazes=_resolve_mazes(path, data["mazes"], protocol == "sequential"),
        algos=_algos(path, data["algos"]),
        seeds=_seeds(path, data.get("seeds")),
        episodes=episodes,
        test_episodes=test_episodes,
        settings=settings,
        tables=tables,
        stack=stack,
        sha256=hashlib.sha256(raw).hexdigest(),
        protocol=protocol,
        test_modes=_test_modes(path, data),
    )
    top_grid = _grid(path, "grid", data.get("grid"))
    for i, entry in enumerate(study.algos):
        for key, values in top_grid.items():
            entry.grid.setdefault(key, values)
        _check_entry(study, i, entry)
    _check_size(study)
    return study


def _check_entry(study: Study, i: int, entry: AlgoEntry) -> None:
    """One algorithm entry against the study: its settings and every grid value make a config."""
    path = study.path
    if "episodes" in entry.settings:
        raise config_error(
            path, f"algos[{i}].settings", "episodes is a study-wide budget; set it at the top level"
        )
    if not algorithm(entry.algo).guided and (
        entry.settings.get("guidance_p") or any(v for v in entry.grid.get("guidance_p", []))
    ):
        raise config_error(
            path,
            f"algos[{i}]",
            f"p (guidance_p) applies to {', '.join(a.name for a in ALGORITHMS.values() if a.guided)} only; "
            f"{entry.algo} never takes the A* action",
        )
    base = {**study.settings, **entry.settings}
    for key, values in entry.grid.items():
        if key in entry.settings:
            raise config_error(path, f"algos[{i}]", f"{key!r} is both a setting and a grid parameter")
        for value in values:  # validate every grid value once, with a clear source
            where = f"algos[{i}] ({entry.algo}) grid {key}={value!r}"
            make_config(path, where, entry.algo, {**base, key: value}, study.episodes)
    make_config(path, f"algos[{i}] ({entry.algo})", entry.algo, base, study.episodes)


def _check_size(study: Study) -> None:
    """A bounded number of runs, and no algorithm cell listed twice."""
    runs = len(study.mazes) * sum(
        len(e.seeds or study.seeds) * math.prod(len(v) for v in e.grid.values()) for e in study.algos
    )
    if runs > MAX_RUNS:
        raise config_error(study.path, "", f"expands to {runs} runs; the limit is {MAX_RUNS}")
    cells = [
        (e.algo, tuple(sorted((k, json.dumps(v)) for k, v in e.settings.items())), tuple(e.grid))
        for e in study.algos
    ]
    if len(set(cells)) != len(cells):
        raise config_error(study.path, "algos", "lists the same algorithm twice with the same settings")
