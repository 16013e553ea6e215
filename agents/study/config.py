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
    settings: {max_steps: 500}       # AgentConfig overrides for every run
    grid: {p: [0.25, 0.5, 0.75]}     # parameter grid for every algorithm (``p`` = guidance_p)
    tables: [algorithms]             # report sections: algorithms, ablation-p, scalability, reward-shaping
    stack: 8                         # most DQN-family runs trained together in one stacked trainer
    protocol: independent            # or sequential (docs/algorithm.md, section 6)

Maze paths are resolved against the config's folder first, then the project root. The
config's shape is checked by the pydantic schema in ``agents.study.config_schema`` (the
algorithm names, the seeds, the settings' and the grid's names and values among it); what it
cannot state is checked here: the maze files, a setting given twice (``p`` and ``guidance_p``),
each grid value made into an ``AgentConfig``, the number of runs. Every problem raises
``AgentError`` naming the file, the field and what to write instead.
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
from agents.learning.algorithms import ALGORITHMS, algorithm
from agents.learning.config import AgentConfig
from agents.study.config_schema import (
    DEFAULT_STACK,
    EXPERIMENT_FORMAT,
    MAX_STACK,
    PARAM_ALIASES,
    PROTOCOLS,
    STUDY_TEST_MODES,
    TABLES,
    AlgoSpec,
    StudyFile,
    refusal,
)
from infra.paths import data_root
from infra.schema import checked
from infra.yamlsafe import YamlFileError, read_yaml
from sim.maze import Maze, MazeError

__all__ = ["DEFAULT_STACK", "EXPERIMENT_FORMAT", "MAX_STACK", "PROTOCOLS", "STUDY_TEST_MODES", "TABLES"]
__all__ += ["AlgoEntry", "Study", "config_error", "load_study", "make_config"]

ROOT = data_root()  # the project folder, or the installed copy's data folder (assets/, saves/mazes/)
DEFAULT_SEEDS = 3
MAX_RUNS = 100_000
MAX_CONFIG_BYTES = 1 << 20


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
        raise config_error(path, where, str(exc)) from None


def _params(path: Path, where: str, data: dict[str, Any] | None, grid: bool = False) -> dict[str, Any]:
    """A ``settings`` mapping (``grid``: a ``grid`` one; their keys and values are the schema's)
    by setting name, ``p`` as ``guidance_p``."""
    out: dict[str, Any] = {}
    for key, values in (data or {}).items():
        name = PARAM_ALIASES.get(key, key)
        if name in out:
            raise config_error(path, where, f"{name!r} is given twice (p is guidance_p)")
        out[name] = list(values) if grid else values
    return out


def _maze_files(path: Path, entry: str) -> list[Path]:
    """The files one ``mazes`` entry names: a path or a glob, against the config's folder first."""
    for base in (path.parent, ROOT):
        pattern = entry if os.path.isabs(entry) else str(base / entry)
        if glob.has_magic(entry):
            matches = [Path(p) for p in sorted(glob.glob(pattern))]
        else:  # os.path.isfile, not Path.is_file: that raised OSError for a too-long name
            matches = [Path(pattern)] if os.path.isfile(pattern) else []
        if matches:
            return matches
    raise config_error(path, "mazes", f"{entry!r} matches no file (looked in {path.parent} and {ROOT})")


def _resolve_mazes(path: Path, data: list[str], sequential: bool = False) -> list[tuple[Path, Maze]]:
    """The study's mazes in order; a file named twice counts once, but in a ``sequential``
    study (one agent through the mazes in order) it is refused: its two stages would share
    one run folder."""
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


def _algos(path: Path, specs: list[AlgoSpec]) -> list[AlgoEntry]:
    return [
        AlgoEntry(
            spec.algo,
            _params(path, f"algos[{i}].settings", spec.settings),
            _params(path, f"algos[{i}].grid", spec.grid, grid=True),
            None if spec.seeds is None else _seeds(spec.seeds),
        )
        for i, spec in enumerate(specs)
    ]


def _seeds(seeds: int | list[int] | None) -> list[int]:
    """The seeds of a (schema-checked) ``seeds``: a count, a list, or the default count."""
    seeds = DEFAULT_SEEDS if seeds is None else seeds
    return list(range(seeds)) if isinstance(seeds, int) else list(seeds)


def load_study(path: str | os.PathLike) -> Study:
    """Read and validate an experiment config; every problem raises ``AgentError`` naming it."""
    path = Path(path)
    try:
        data, raw = read_yaml(path, MAX_CONFIG_BYTES, "an experiment config")
    except YamlFileError as exc:
        hint = "; quote values holding [ ] or { }, e.g. globs" if exc.kind == "yaml" else ""
        raise AgentError(f"{exc}{hint}") from None
    file = checked(StudyFile, data, lambda problem: refusal(path, problem))
    settings = _params(path, "settings", file.settings)
    if "episodes" in settings:  # held to the top level's range
        if "episodes" in data:
            raise config_error(path, "settings", "episodes is set both here and at the top level; keep one")
        file = checked(StudyFile, {**data, "episodes": settings.pop("episodes")}, lambda p: refusal(path, p))
    study = Study(
        path=path,
        name=path.stem if file.name is None else file.name.strip(),
        description=file.description.strip(),
        mazes=_resolve_mazes(path, file.mazes, file.protocol == "sequential"),
        algos=_algos(path, file.algos),
        seeds=_seeds(file.seeds),
        episodes=2000 if file.episodes is None else file.episodes,
        test_episodes=file.test_episodes,
        settings=settings,
        tables=list(dict.fromkeys(file.tables)),
        stack=file.stack,
        sha256=hashlib.sha256(raw).hexdigest(),
        protocol=file.protocol,
        test_modes=list(dict.fromkeys(file.test_modes)),
    )
    top_grid = _params(path, "grid", file.grid, grid=True)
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
