"""The one smoothing of every learning curve: report figures, run plots, the app's live plots."""

from __future__ import annotations

import numpy as np


def moving_average(values: np.ndarray, window: int) -> np.ndarray:
    """Mean of the last ``window`` values at every index (fewer at the start)."""
    values = np.asarray(values, dtype=float)
    if len(values) == 0:
        return values
    csum = np.cumsum(np.insert(values, 0, 0.0))
    idx = np.arange(1, len(values) + 1)
    lo = np.maximum(0, idx - window)
    return (csum[idx] - csum[lo]) / (idx - lo)


#: Fewer values than this are shown whole: too few to tell the bulk from the outliers.
BULK_MIN_VALUES = 20
#: Tukey's outer fences: this many interquartile ranges beyond the quartiles.
BULK_FENCES = 3.0


def bulk_limits(values: np.ndarray) -> tuple[float, float]:
    """The y range of a reward curve that shows its bulk: the values within Tukey's outer fences
    (3 interquartile ranges beyond the quartiles), so a few early episodes of -175 000 (an agent
    looping until the step limit) do not flatten the rest into a line; the whole range for fewer
    than ``BULK_MIN_VALUES`` values. The app's live plot and the saved ``plots/learning.png``
    both scale by it; each says how many values lie beyond."""
    values = np.asarray(values, dtype=float)
    if len(values) == 0:
        return (0.0, 1.0)
    lo, hi = float(values.min()), float(values.max())
    if len(values) >= BULK_MIN_VALUES:
        q1, q3 = (float(v) for v in np.percentile(values, [25, 75]))
        fence = BULK_FENCES * (q3 - q1)
        lo, hi = max(lo, q1 - fence), min(hi, q3 + fence)
    return (lo, hi) if hi > lo else (lo, lo + 1.0)
