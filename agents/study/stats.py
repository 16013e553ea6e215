"""A study's numbers: ``results.csv`` (one row per run) and the statistics of the report.

A *cell* is one (maze, algorithm, params) combination; its runs differ only by seed.

- Per cell, every run-level metric is reported as **mean ± sd over seeds** (sample sd,
  ``ddof=1``; undefined for one seed).
- Tests compare two cells on their **per-episode test data** (``test_episodes.json``),
  pooled over seeds, as the paper does with its 100 test episodes: **Welch's t-test**
  (``scipy.stats.ttest_ind(equal_var=False)``) for continuous metrics (steps, visited cells,
  time, reward) and **chi-square** (``scipy.stats.chi2_contingency``, Yates-corrected for
  2×2 tables as scipy does by default) for goal / collision outcomes. Pooling treats the
  episodes as independent; they are clustered by seed, so ``seed_welch`` also compares the
  per-seed means (n = seeds) for the headline claims.
- Goal rates carry **Wilson 95 % intervals** (``scipy.stats.binomtest(k, n)
  .proportion_ci(method='wilson')``) over the pooled test episodes.

Degenerate cases are decided here, not left to scipy's NaNs: a t-test between two samples
with no variance has p = 1 when their means are equal and p = 0 otherwise; a chi-square
table with fewer than two non-empty rows or columns (e.g. both cells always hit a wall) has
p = 1 (the paper prints 1.000 for those).
"""

from __future__ import annotations

import csv
import io
import json
import math
import re
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Sequence

import numpy as np

from sim.env import REASONS
from sim.fileio import atomic_write_text

COLLISIONS = ("wall", "corner", "dynamic")
#: per-episode test metrics that the t-tests compare (name in test_episodes.json -> label)
EPISODE_METRICS = {
    "visited_pct": "Visited cells (%)",
    "steps": "Steps",
    "seconds": "Time (s)",
    "reward": "Reward",
}
_FAMILY = re.compile(r"-k\d+$")


# ---------------------------------------------------------------------------- tests


@dataclass(frozen=True)
class Significance:
    """A test statistic and its two-sided p-value."""

    statistic: float
    p: float
    dof: float | None = None


def mean_sd(values: Iterable[float]) -> tuple[float, float]:
    """Mean and sample standard deviation (``ddof=1``); sd is NaN below two values."""
    arr = np.asarray([v for v in values if v is not None], dtype=float)
    arr = arr[np.isfinite(arr)]
    if arr.size == 0:
        return math.nan, math.nan
    return float(arr.mean()), float(arr.std(ddof=1)) if arr.size > 1 else math.nan


def mean_ci(values: Iterable[float], confidence: float = 0.95) -> tuple[float, float]:
    """Student-t confidence interval of the mean: ``mean ± t(n-1) · sd / sqrt(n)``."""
    from scipy import stats

    arr = np.asarray(list(values), dtype=float)
    if arr.size < 2:
        return math.nan, math.nan
    mean, sd = float(arr.mean()), float(arr.std(ddof=1))
    half = float(stats.t.ppf(0.5 + confidence / 2, arr.size - 1)) * sd / math.sqrt(arr.size)
    return mean - half, mean + half


def welch_t(a: Sequence[float], b: Sequence[float]) -> Significance:
    """Welch's unequal-variance t-test, two-sided (``ttest_ind(equal_var=False)``)."""
    from scipy import stats

    x, y = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if x.size < 2 or y.size < 2:
        return Significance(math.nan, math.nan)
    if np.ptp(x) == 0 and np.ptp(y) == 0:
        same = bool(x[0] == y[0])
        return Significance(0.0 if same else math.copysign(math.inf, x[0] - y[0]), 1.0 if same else 0.0)
    with warnings.catch_warnings():  # near-constant samples: scipy warns, the p-value stands
        warnings.simplefilter("ignore", RuntimeWarning)
        res = stats.ttest_ind(x, y, equal_var=False)
    return Significance(float(res.statistic), float(res.pvalue), float(getattr(res, "df", math.nan)))


def chi_square(table: Sequence[Sequence[float]]) -> Significance:
    """Chi-square test of independence on a contingency table (rows: groups, cols: outcomes).

    All-zero rows and columns are dropped; fewer than two of either left -> p = 1.
    """
    from scipy import stats

    arr = np.asarray(table, dtype=float)
    arr = arr[arr.sum(1) > 0][:, arr.sum(0) > 0] if arr.size else arr
    if arr.ndim != 2 or arr.shape[0] < 2 or arr.shape[1] < 2:
        return Significance(0.0, 1.0, 0.0)
    res = stats.chi2_contingency(arr)
    return Significance(float(res.statistic), float(res.pvalue), float(res.dof))


def goal_chi_square(goals_a: int, n_a: int, goals_b: int, n_b: int) -> Significance:
    """Chi-square on the 2×2 table goal / not goal of two groups."""
    return chi_square([[goals_a, n_a - goals_a], [goals_b, n_b - goals_b]])


def wilson(successes: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """Wilson score interval of a proportion (``binomtest(...).proportion_ci('wilson')``)."""
    from scipy import stats

    if n <= 0:
        return math.nan, math.nan
    ci = stats.binomtest(int(successes), int(n)).proportion_ci(confidence_level=confidence, method="wilson")
    return float(ci.low), float(ci.high)


def proportion_sd(successes: int, n: int) -> float:
    """Standard error of a proportion, ``sqrt(p (1 - p) / n)`` (the paper's "96.00 ± 1.96")."""
    if n <= 0:
        return math.nan
    p = successes / n
    return math.sqrt(p * (1 - p) / n)


# ---------------------------------------------------------------------------- records


@dataclass
class RunRecord:
    """Everything the report needs from one finished run folder."""

    name: str
    path: Path
    maze: str
    family: str
    """The maze name without a ``-k<obstacles>`` suffix: env-09-k3 -> env-09."""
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


def family_of(maze_name: str) -> str:
    """env-09-k3 -> env-09; other names unchanged."""
    return _FAMILY.sub("", maze_name)


def _number(text: str) -> Any:
    if text == "":
        return None
    try:
        value = float(text)
    except ValueError:
        return text
    return int(value) if value.is_integer() and "." not in text and "e" not in text.lower() else value


def read_metrics(path: Path) -> list[dict[str, Any]]:
    """metrics.csv as dicts with numbers parsed (empty cells -> None)."""
    with path.open(encoding="utf-8", newline="") as handle:
        return [{k: _number(v) for k, v in row.items()} for row in csv.DictReader(handle)]


def load_record(run) -> RunRecord:
    """Read a finished run of a study (``agents.study.experiment.PlannedRun``)."""
    folder = Path(run.out_dir)
    test = json.loads((folder / "test.json").read_text(encoding="utf-8"))
    train = json.loads((folder / "train.json").read_text(encoding="utf-8"))
    episodes_data = json.loads((folder / "test_episodes.json").read_text(encoding="utf-8"))
    episodes = [
        {k: v for k, v in e.items() if k not in ("path", "obstacle_paths")}
        for e in episodes_data.get("episodes", [])
    ]
    sampled_path = folder / "test_sampled.json"
    sampled = json.loads(sampled_path.read_text(encoding="utf-8")) if sampled_path.is_file() else None
    return RunRecord(
        name=run.name,
        path=folder,
        maze=run.maze.name,
        family=family_of(run.maze.name),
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
        sampled=sampled if isinstance(sampled, dict) else None,
    )


def load_records(runs: Iterable) -> tuple[list[RunRecord], list[str]]:
    """The finished runs' records and the names of runs that could not be read."""
    records, missing = [], []
    for run in runs:
        try:
            records.append(load_record(run))
        except (OSError, ValueError, KeyError):
            missing.append(run.name)
    return records, missing


# ---------------------------------------------------------------------------- results.csv

_LEAD = ("run", "maze", "family", "obstacles", "algo", "cell", "seed")


def result_row(record: RunRecord) -> dict[str, Any]:
    """One results.csv row: identity, grid params, every train.json and test.json metric,
    plus training metrics derived from metrics.csv."""
    row: dict[str, Any] = {
        "run": record.name,
        "maze": record.maze,
        "family": record.family,
        "obstacles": record.obstacles,
        "algo": record.algo,
        "cell": record.cell,
        "seed": record.seed,
    }
    for key, value in record.params.items():
        row[f"param_{key}"] = value
    for key, value in record.train.items():
        if key in ("algo", "maze", "seed"):
            continue
        if isinstance(value, dict):
            for sub, v in value.items():
                row[f"train_{key}_{sub}"] = v
        elif not isinstance(value, list):
            row[f"train_{key}"] = value
    last = record.history[-100:]
    row["train_goal_rate_last100"] = sum(h["reason"] == "goal" for h in last) / len(last) if last else None
    row["train_seconds_mean"] = record.train_mean("seconds")
    for reason in REASONS:
        row[f"train_end_{reason}"] = sum(h["reason"] == reason for h in record.history)
    for key, value in record.test.items():
        if key in ("algo", "maze", "seed"):
            continue
        if key == "end_reasons" and isinstance(value, dict):
            for reason in REASONS:
                row[f"test_end_{reason}"] = value.get(reason, 0)
        elif isinstance(value, dict):
            for sub, v in value.items():
                row[f"test_{key}_{sub}"] = v
        elif not isinstance(value, list):
            row[f"test_{key}"] = value
    if record.sampled is not None:
        for key in ("goal_rate", "steps_mean", "visited_pct_mean", "reward_mean", "path_ratio_mean"):
            row[f"sampled_{key}"] = record.sampled.get(key)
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


# ---------------------------------------------------------------------------- cells


@dataclass
class Cell:
    """The seeds of one (maze, algorithm, params) combination."""

    maze: str
    cell: str
    algo: str
    params: dict[str, Any]
    family: str
    obstacles: int
    runs: list[RunRecord] = field(default_factory=list)

    @property
    def seeds(self) -> int:
        """Number of runs (seeds) in the cell."""
        return len(self.runs)

    def over_seeds(self, value_of) -> tuple[float, float]:
        """Mean ± sd over seeds of ``value_of(run)``."""
        return mean_sd(value_of(r) for r in self.runs)

    def test_mean_sd(self, key: str) -> tuple[float, float]:
        """Mean ± sd over seeds of a test.json value (e.g. goal_rate, steps_mean)."""
        return self.over_seeds(lambda r: r.test.get(key))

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


def moving_average(values: np.ndarray, window: int) -> np.ndarray:
    """Mean of the last ``window`` values at every index (fewer at the start); the one
    smoothing of every learning curve (report figures, run plots, the app's live plots)."""
    values = np.asarray(values, dtype=float)
    if len(values) == 0:
        return values
    csum = np.cumsum(np.insert(values, 0, 0.0))
    idx = np.arange(1, len(values) + 1)
    lo = np.maximum(0, idx - window)
    return (csum[idx] - csum[lo]) / (idx - lo)


def build_cells(records: list[RunRecord]) -> list[Cell]:
    """Group runs into cells, in the order they first appear (the study's grid order)."""
    cells: dict[tuple[str, str], Cell] = {}
    for record in records:
        key = (record.maze, record.cell)
        if key not in cells:
            cells[key] = Cell(
                record.maze, record.cell, record.algo, dict(record.params), record.family, record.obstacles
            )
        cells[key].runs.append(record)
    return list(cells.values())


def compare_cells(a: Cell, b: Cell) -> dict[str, Significance]:
    """a against b on pooled test episodes: Welch per continuous metric, chi-square on goal
    vs not goal (``goal``) and on the full end-reason distribution (``reasons``), and Welch
    on the per-seed goal rates (``goal_seeds``)."""
    out = {key: welch_t(a.pooled(key), b.pooled(key)) for key in EPISODE_METRICS}
    out["goal"] = goal_chi_square(*a.goals(), *b.goals())
    ra, rb = a.reasons(), b.reasons()
    out["reasons"] = chi_square([[ra.get(r, 0) for r in REASONS], [rb.get(r, 0) for r in REASONS]])
    out["goal_seeds"] = welch_t([r.test["goal_rate"] for r in a.runs], [r.test["goal_rate"] for r in b.runs])
    return out
