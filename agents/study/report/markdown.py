"""The report's formatting helpers, in one place: numbers, intervals, p-values, markdown tables.

Every table of ``report.md`` and every comparison printed after a study is written with these.
"""

from __future__ import annotations

import math
from typing import Any

from agents.learning.algorithms import label
from infra.names import printable

ALPHA = 0.05
DASH = "—"


def display(cell: str) -> str:
    """``ddqna p=0.25`` -> ``DDQNA p=0.25``."""
    algo, _, rest = cell.partition(" ")
    return label(algo) + (f" {rest}" if rest else "")


def finite(value: Any) -> bool:
    """A real, finite number (not a bool, None or NaN)."""
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def num(value: Any, digits: int = 2) -> str:
    """A number with ``digits`` decimals, or a dash."""
    return f"{value:.{digits}f}" if finite(value) else DASH


def pm(mean: float, sd: float, digits: int = 2) -> str:
    """``mean ± sd`` (just the mean when sd is undefined)."""
    if not finite(mean):
        return DASH
    return f"{mean:.{digits}f} ± {sd:.{digits}f}" if finite(sd) else f"{mean:.{digits}f}"


def with_paper(ours: str, theirs: Any, digits: int | None = None) -> str:
    """``ours (paper)``, the paper's value as printed (or to ``digits`` decimals when it is
    derived); just ours when the paper has no value."""
    if theirs is None:
        return ours
    if not finite(theirs):
        return f"{ours} ({theirs})"
    return f"{ours} ({theirs:.{digits}f})" if digits is not None else f"{ours} ({theirs:.8g})"


def pval(p: float) -> str:
    """A p-value, bold when significant at ALPHA."""
    if not finite(p):
        return DASH
    text = "< 0.001" if p < 0.001 else f"{p:.3f}"
    return f"**{text}**" if p < ALPHA else text


def interval(lo: float, hi: float, digits: int = 1, scale: float = 1.0) -> str:
    """``[lo, hi]``."""
    if not (finite(lo) and finite(hi)):
        return DASH
    return f"[{lo * scale:.{digits}f}, {hi * scale:.{digits}f}]"


def _cell(value: Any) -> str:
    """One table cell: a maze name holding a newline or a ``|`` would end the row."""
    return printable(str(value)).replace("|", "\\|")


def table(header: list[str], rows: list[list[str]], align: list[str] | None = None) -> str:
    """A GitHub-flavoured markdown table."""
    align = align or ["l"] + ["r"] * (len(header) - 1)
    marks = {"l": ":---", "r": "---:", "c": ":---:"}
    lines = ["| " + " | ".join(header) + " |", "| " + " | ".join(marks[a] for a in align) + " |"]
    lines += ["| " + " | ".join(_cell(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def duration(seconds: float) -> str:
    """``1 h 03 min``, ``4 min 12 s`` or ``38.2 s``."""
    if not finite(seconds):
        return DASH
    if seconds >= 3600:
        return f"{int(seconds // 3600)} h {int(seconds % 3600 // 60):02d} min"
    if seconds >= 60:
        return f"{int(seconds // 60)} min {int(seconds % 60):02d} s"
    return f"{seconds:.1f} s"
