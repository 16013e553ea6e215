"""A study's plan: every (maze, algorithm, params, seed) as one run and its folder's name.

A run's folder is ``DIR/runs/<maze>__<algo>[__p=0.25]__s<seed>`` (only grid parameters appear
in the name). Under the sequential protocol (docs/algorithm.md, section 6) each run also names
the run of the previous maze it starts from.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from agents.learning.config import AgentConfig
from agents.study.config import Study, config_error, make_config
from infra.names import printable, safe_component
from sim.maze import Maze

#: how a grid parameter appears in a run folder's name
PARAM_TAGS = {"guidance_p": "p"}
#: the longest run folder name (a maze name alone is at most 80 characters of it)
RUN_NAME_LIMIT = 160


def format_value(value: Any) -> str:
    """A grid value as it appears in names and tables: 0.25, 0.5, 64, true."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return f"{value:.6g}"
    return str(value)


def param_tags(params: dict[str, Any]) -> list[str]:
    """``["p=0.25", ...]``: the grid parameters as they appear in names and cell labels."""
    return [f"{PARAM_TAGS.get(k, k)}={format_value(v)}" for k, v in params.items()]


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
    test_modes: tuple[str, ...] = ()
    """Tests after the greedy one (the study's ``test_modes``; ``dropout`` for DQN-family runs)."""

    @property
    def cell(self) -> str:
        """The cell's label without the maze: ``ddqna`` or ``ddqna p=0.25``."""
        return " ".join([self.algo] + param_tags(self.params))


def run_folder_name(maze_name: str, algo: str, params: dict[str, Any], seed: int) -> str:
    """``<maze>__<algo>[__p=0.25]__s<seed>``: each part, and the whole, one safe bounded
    file name (``infra.names.safe_component``), whatever the maze file or the grid holds."""
    parts = [maze_name, algo] + param_tags(params) + [f"s{seed}"]
    return safe_component("__".join(safe_component(part, "_") for part in parts), limit=RUN_NAME_LIMIT)


def grid_points(grid: dict[str, list[Any]]) -> list[dict[str, Any]]:
    """Every combination of a parameter grid, the last parameter varying fastest."""
    points: list[dict[str, Any]] = [{}]
    for key, values in grid.items():
        points = [{**point, key: value} for point in points for value in values]
    return points


def _folder_clash(study: Study, name: str, first: int, second: int) -> Exception:
    """Two runs would share the folder ``name``: from two mazes whose names make one file
    name (``a b`` and ``a/b``), or from two variants of one algorithm."""
    if first != second:
        names = ", ".join(repr(printable(study.mazes[i][1].name)) for i in (first, second))
        return config_error(
            study.path,
            "mazes",
            f"the mazes named {names} make one run folder name ({name!r}); give one of them another name",
        )
    return config_error(
        study.path,
        "algos",
        f"two runs would share the folder {name!r}; give the algorithm's variants different grid values",
    )


def expand(study: Study, out_dir: str | os.PathLike) -> list[PlannedRun]:
    """The study's runs in grid order: maze, then algorithm, then params, then seed."""
    out_dir = Path(out_dir)
    runs: list[PlannedRun] = []
    seen: dict[str, int] = {}  # run folder name -> the index of the maze it came from
    previous: dict[tuple[int, str, int], str] = {}  # (algo entry, cell, seed) -> the chain's last run
    for stage, (maze_path, maze) in enumerate(study.mazes):
        for i, entry in enumerate(study.algos):
            for params in grid_points(entry.grid):
                settings = {**study.settings, **entry.settings, **params}
                config = make_config(study.path, f"algos[{i}]", entry.algo, settings, study.episodes)
                for seed in entry.seeds or study.seeds:
                    name = run_folder_name(maze.name, entry.algo, params, seed)
                    if name in seen:
                        raise _folder_clash(study, name, seen[name], stage)
                    seen[name] = stage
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
                            test_modes=tuple(study.test_modes),
                        )
                    )
                    previous[chain] = name
    return runs
