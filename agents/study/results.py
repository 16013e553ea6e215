"""A study's read model: its finished run folders read once, and ``results.csv``.

:func:`load_records` reads every finished run folder once into a :class:`RunRecord`;
``results.csv`` (one row per run, :func:`write_results_csv`) is written from those records, and
:func:`build_cells` groups them into the cells every report table and figure reads. The
comparisons made after a study (``protocols``, ``equivalence``, ``learning_table``) read
``results.csv`` back with :func:`read_results`.
"""

from __future__ import annotations

import csv
import io
import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable

import numpy as np

from agents.curves import moving_average
from agents.study.stats import Significance, chi_square, goal_chi_square, welch_t
from infra.fileio import atomic_write_text
from sim.env import REASONS

RESULTS_NAME = "results.csv"
COLLISIONS = ("wall", "corner", "dynamic")
#: per-episode test metrics that the t-tests compare (name in test_episodes.json -> label)
EPISODE_METRICS = {
    "visited_pct": "Visited cells (%)",
    "steps": "Steps",
    "seconds": "Time (s)",
    "reward": "Reward",
}
_SERIES = re.compile(r"-k\d+$")


@dataclass
class RunRecord:
    """Everything the report needs from one finished run folder."""

    name: str
    path: Path
    maze: str
    series: str
    """The maze's obstacle series: its name without a ``-k<obstacles>`` suffix (env-09-k3 ->
    env-09); results.csv calls the column ``family``."""
    obstacles: int
    algo: str
    cell: str
    params: dict[str, Any]
    seed: int
    train: dict[str, Any]
    test: dict[str, Any]
    history: list[dict[str, Any]]
    """metrics.csv rows, numbers parsed."""
    episodes: list[dict[str, Any]] = field(default_factory=list)
    """test episodes without their paths."""
    config: dict[str, Any] = field(default_factory=dict)
    """The run's AgentConfig as plain data."""
    shape: tuple[int, int] = (0, 0)
    """The maze's (rows, cols)."""
    sampled: dict[str, Any] | None = None
    """SB3 baselines: the test summary with sampled actions (``test_sampled.json``)."""
    dropout: dict[str, Any] | None = None
    """DQN-family runs of a study with ``test_modes: [dropout]``: the test summary with the
    training dropout left on (``test_dropout.json``)."""

    @property
    def train_goal_rate(self) -> float:
        """Share of training episodes that reached the goal."""
        return (
            sum(h["reason"] == "goal" for h in self.history) / len(self.history) if self.history else math.nan
        )

    def train_mean(self, key: str) -> float:
        """Mean of a metrics.csv column over the training episodes."""
        values = [h[key] for h in self.history if isinstance(h.get(key), (int, float))]
        return float(np.mean(values)) if values else math.nan

    def test_values(self, key: str) -> np.ndarray:
        """One value per test episode."""
        return np.asarray([e[key] for e in self.episodes], dtype=float)


def series_of(maze_name: str) -> str:
    """The obstacle series of a maze: env-09-k3 -> env-09; other names unchanged."""
    return _SERIES.sub("", maze_name)


def _number(text: str) -> Any:
    if text == "":
        return None
    try:
        value = float(text)
    except ValueError:
        return text
    return int(value) if value.is_integer() and "." not in text and "e" not in text.lower() else value


def read_metrics(path: Path) -> list[dict[str, Any]]:
    """A CSV file (``metrics.csv``, ``results.csv``) as dicts, numbers parsed (empty cells -> None)."""
    with path.open(encoding="utf-8", newline="") as handle:
        return [{k: _number(v) for k, v in row.items()} for row in csv.DictReader(handle)]


def load_record(run) -> RunRecord:
    """Read a finished run of a study (``agents.study.plan.PlannedRun``)."""
    folder = Path(run.out_dir)
    test = json.loads((folder / "test.json").read_text(encoding="utf-8"))
    train = json.loads((folder / "train.json").read_text(encoding="utf-8"))
    episodes_data = json.loads((folder / "test_episodes.json").read_text(encoding="utf-8"))
    episodes = [
        {k: v for k, v in e.items() if k not in ("path", "obstacle_paths")}
        for e in episodes_data.get("episodes", [])
    ]
    sampled, dropout = (_extra_test(folder / name) for name in ("test_sampled.json", "test_dropout.json"))
    return RunRecord(
        name=run.name,
        path=folder,
        maze=run.maze.name,
        series=series_of(run.maze.name),
        obstacles=len(run.maze.obstacles),
        algo=run.algo,
        cell=run.cell,
        params=dict(run.params),
        seed=run.seed,
        train=train,
        test=test,
        history=read_metrics(folder / "metrics.csv"),
        episodes=episodes,
        config=run.config.to_dict(),
        shape=(run.maze.rows, run.maze.cols),
        sampled=sampled,
        dropout=dropout,
    )


def _extra_test(path: Path) -> dict[str, Any] | None:
    """A test summary beside ``test.json`` (another test mode), or None when there is none."""
    data = json.loads(path.read_text(encoding="utf-8")) if path.is_file() else None
    return data if isinstance(data, dict) else None


def load_records(runs: Iterable) -> tuple[list[RunRecord], list[str]]:
    """The finished runs' records and the names of runs that could not be read."""
    records, missing = [], []
    for run in runs:
        try:
            records.append(load_record(run))
        except (OSError, ValueError, KeyError):
            missing.append(run.name)
    return records, missing


#: the figures results.csv keeps of each extra test mode (``sampled_*``, ``dropout_*``)
EXTRA_TEST_COLUMNS = ("goal_rate", "steps_mean", "visited_pct_mean", "reward_mean", "path_ratio_mean")
_LEAD = ("run", "maze", "family", "obstacles", "algo", "cell", "seed")


def _flat(prefix: str, summary: dict[str, Any]) -> dict[str, Any]:
    """A train.json or test.json summary as results.csv columns: ``<prefix>_<key>``, one column
    per entry of a nested mapping (``<prefix>_end_<reason>`` for every reason of ``end_reasons``),
    lists and the run's identity left out."""
    out: dict[str, Any] = {}
    for key, value in summary.items():
        if key in ("algo", "maze", "seed", "mode") or isinstance(value, list):
            continue
        if key == "end_reasons" and isinstance(value, dict):
            out.update({f"{prefix}_end_{reason}": value.get(reason, 0) for reason in REASONS})
        elif isinstance(value, dict):
            out.update({f"{prefix}_{key}_{sub}": v for sub, v in value.items()})
        else:
            out[f"{prefix}_{key}"] = value
    return out


def result_row(record: RunRecord) -> dict[str, Any]:
    """One results.csv row: identity, grid params, every train.json and test.json metric,
    plus training metrics derived from metrics.csv."""
    row: dict[str, Any] = {
        "run": record.name,
        "maze": record.maze,
        "family": record.series,
        "obstacles": record.obstacles,
        "algo": record.algo,
        "cell": record.cell,
        "seed": record.seed,
    }
    for key, value in record.params.items():
        row[f"param_{key}"] = value
    row.update(_flat("train", record.train))
    last = record.history[-100:]
    row["train_goal_rate_last100"] = sum(h["reason"] == "goal" for h in last) / len(last) if last else None
    row["train_seconds_mean"] = record.train_mean("seconds")
    for reason in REASONS:
        row[f"train_end_{reason}"] = sum(h["reason"] == reason for h in record.history)
    row.update(_flat("test", record.test))
    for mode, extra in (("sampled", record.sampled), ("dropout", record.dropout)):
        if extra is not None:
            for key in EXTRA_TEST_COLUMNS:
                row[f"{mode}_{key}"] = extra.get(key)
    return row


def results_csv_text(records: list[RunRecord]) -> str:
    """results.csv text: the union of every row's columns, identity columns first."""
    rows = [result_row(r) for r in records]
    columns: list[str] = list(_LEAD)
    for row in rows:
        for key in row:
            if key not in columns:
                columns.append(key)
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(columns)
    for row in rows:
        writer.writerow(
            [
                ""
                if row.get(c) is None or (isinstance(row.get(c), float) and not math.isfinite(row[c]))
                else (f"{row[c]:.6g}" if isinstance(row[c], float) else row[c])
                for c in columns
            ]
        )
    return out.getvalue()


def write_results_csv(path: Path, records: list[RunRecord]) -> Path:
    """Write results.csv atomically."""
    atomic_write_text(path, results_csv_text(records))
    return path


@dataclass
class CellResults:
    """The runs (one per seed) of one (maze, algorithm, params) combination."""

    maze: str
    cell: str
    """The cell's label without the maze, as ``PlannedRun.cell``: ``ddqna p=0.25``."""
    algo: str
    params: dict[str, Any]
    series: str
    obstacles: int
    runs: list[RunRecord] = field(default_factory=list)

    @property
    def seeds(self) -> int:
        """Number of runs (seeds) in the cell."""
        return len(self.runs)

    def pooled(self, key: str) -> np.ndarray:
        """Every seed's per-episode test values of ``key``, concatenated."""
        arrays = [r.test_values(key) for r in self.runs]
        return np.concatenate(arrays) if arrays else np.zeros(0)

    def reasons(self) -> dict[str, int]:
        """Test episode end reasons summed over seeds."""
        counts = {reason: 0 for reason in REASONS}
        for run in self.runs:
            for episode in run.episodes:
                counts[episode["reason"]] = counts.get(episode["reason"], 0) + 1
        return counts

    def goals(self) -> tuple[int, int]:
        """(goal episodes, test episodes), pooled over seeds."""
        reasons = self.reasons()
        return reasons.get("goal", 0), sum(reasons.values())

    def curve(self, window: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Training goal rate (moving average over ``window`` episodes) against episode:
        (episode numbers, mean over seeds, sd over seeds); runs are cut to the shortest."""
        series = [
            np.asarray([h["reason"] == "goal" for h in r.history], dtype=float)
            for r in self.runs
            if r.history
        ]
        if not series:
            return np.zeros(0), np.zeros(0), np.zeros(0)
        length = min(len(s) for s in series)
        smooth = np.stack([moving_average(s[:length], window) for s in series])
        sd = smooth.std(0, ddof=1) if len(series) > 1 else np.zeros(length)
        return np.arange(1, length + 1), smooth.mean(0), sd


def build_cells(records: list[RunRecord]) -> list[CellResults]:
    """Group runs into cells, in the order they first appear (the study's grid order)."""
    cells: dict[tuple[str, str], CellResults] = {}
    for record in records:
        key = (record.maze, record.cell)
        if key not in cells:
            cells[key] = CellResults(
                record.maze, record.cell, record.algo, dict(record.params), record.series, record.obstacles
            )
        cells[key].runs.append(record)
    return list(cells.values())


def compare_cells(a: CellResults, b: CellResults) -> dict[str, Significance]:
    """a against b on pooled test episodes: Welch per continuous metric, chi-square on goal
    vs not goal (``goal``) and on the full end-reason distribution (``reasons``), and Welch
    on the per-seed goal rates (``goal_seeds``)."""
    out = {key: welch_t(a.pooled(key), b.pooled(key)) for key in EPISODE_METRICS}
    out["goal"] = goal_chi_square(*a.goals(), *b.goals())
    ra, rb = a.reasons(), b.reasons()
    out["reasons"] = chi_square([[ra.get(r, 0) for r in REASONS], [rb.get(r, 0) for r in REASONS]])
    out["goal_seeds"] = welch_t([r.test["goal_rate"] for r in a.runs], [r.test["goal_rate"] for r in b.runs])
    return out


def read_results(study_dir: str | Path) -> list[dict[str, Any]]:
    """``STUDY_DIR/results.csv`` as one dict per run, numbers parsed (empty cells -> None)."""
    return read_metrics(Path(study_dir) / RESULTS_NAME)
