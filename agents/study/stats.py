"""The statistics of a study's report: means over seeds, significance tests, intervals.

A *cell* is one (maze, algorithm, params) combination; its runs differ only by seed
(``agents.study.results.CellResults``).

- Per cell, every run-level metric is reported as **mean ± sd over seeds** (sample sd,
  ``ddof=1``; undefined for one seed).
- Tests compare two cells on their **per-episode test data** (``test_episodes.json``),
  pooled over seeds, as the paper does with its 100 test episodes: **Welch's t-test**
  (``scipy.stats.ttest_ind(equal_var=False)``) for continuous metrics (steps, visited cells,
  time, reward) and **chi-square** (``scipy.stats.chi2_contingency``, Yates-corrected for
  2×2 tables as scipy does by default) for goal / collision outcomes. Pooling treats the
  episodes as independent; they are clustered by seed, so ``goal_seeds`` also compares the
  per-seed means (n = seeds) for the headline claims.
- Goal rates carry **Wilson 95 % intervals** (``scipy.stats.binomtest(k, n)
  .proportion_ci(method='wilson')``) over the pooled test episodes.

Degenerate cases are decided here, not left to scipy's NaNs: a t-test between two samples
with no variance has p = 1 when their means are equal and p = 0 otherwise; a chi-square
table with fewer than two non-empty rows or columns (e.g. both cells always hit a wall) has
p = 1 (the paper prints 1.000 for those).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Iterable, Sequence

import numpy as np

# app/ui/plots.py imports the curve smoothing from here; its home is agents.curves
from agents.curves import moving_average  # noqa: F401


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
