"""The report's sections, one registry, and ``build_report`` that puts ``report.md`` together.

A config's ``tables`` names the sections (``agents.study.config.TABLES``); each is built by its
own module from the study's cells. The time section, the figures and the method notes follow
in every report.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

from agents.study.report.ablation import ablation_tables
from agents.study.report.algorithms import algorithms_section
from agents.study.report.dropout import dropout_section
from agents.study.report.index import CellIndex
from agents.study.report.reward_shaping import reward_shaping_tables
from agents.study.report.scalability import scalability_tables
from agents.study.report.timing import time_section
from agents.study.results import CellResults, RunRecord, result_row
from infra.fileio import atomic_write_text
from infra.names import printable


@dataclass(frozen=True)
class Section:
    """One section of the report a config can ask for."""

    title: str
    build: Callable[[CellIndex], list[str]]
    """The section's markdown blocks from the study's cells."""


#: every section by its name in a config's ``tables``, in the order the paper has them
SECTIONS = {
    "algorithms": Section("## Algorithms (paper Tables 6, 7, 9, 10)", algorithms_section),
    "ablation-p": Section("## The A* probability p (paper Tables 2 and 3)", ablation_tables),
    "scalability": Section("## Maze size and obstacle count (paper Tables 11 and 12)", scalability_tables),
    "reward-shaping": Section("## Reward shaping alone (paper Table 13)", reward_shaping_tables),
}


def build_report(
    *,
    title: str,
    description: str,
    config_path: str,
    tables: list[str],
    records: list[RunRecord],
    cells: list[CellResults],
    study_json: dict[str, Any],
    missing: list[str],
    figures: list[str],
    extra_times: dict[str, float] | None = None,
    seeds: int,
    episodes: int,
    test_episodes: int,
    settings: dict[str, Any] | None = None,
) -> str:
    """The report's markdown text."""
    index = CellIndex(cells)
    algos = list(dict.fromkeys(c.cell for c in cells))
    lines = [f"# Study `{printable(title)}`\n"]
    if description:
        lines.append(description + "\n")
    lines.append(
        f"Config `{config_path}` · {len(records)} runs: {len(index.mazes)} mazes × {len(algos)} algorithm cells × "
        f"{_seed_counts(cells, algos, seeds)} · "
        f"{episodes} training episodes and {test_episodes} test episodes per run"
        + (" · settings " + ", ".join(f"{k}={v}" for k, v in settings.items()) if settings else "")
        + f" · written {time.strftime('%Y-%m-%d %H:%M')}.\n"
    )
    if missing:
        lines.append(
            f"**Incomplete:** {len(missing)} runs have no results yet ({', '.join(missing[:6])}{', …' if len(missing) > 6 else ''}); "
            "the tables use the finished runs only. Re-run the same command to finish them.\n"
        )
    lines.append(
        "How to read it: the paper reports one run per cell; we train every cell with several seeds and give "
        "mean ± sd over seeds, the paper's value beside ours in parentheses. Significance tests use the "
        "per-episode test data pooled over seeds (as the paper tests its 100 episodes); *Seeds* columns test the "
        "per-seed values instead. Times are not comparable with the paper's (it timed a rendering Pygame loop; "
        "ours are headless, and a stacked run's training time is shared by every run of its batch).\n"
    )
    if not records:
        lines.append("*No finished runs yet.*\n")
    for name in tables if records else []:
        section = SECTIONS[name]
        lines.append(section.title + "\n")
        lines += section.build(index)
    if any(r.dropout is not None for r in records):  # the config's test_modes: [dropout]
        lines.append("## The test with dropout left on (paper Table 7 three ways)\n")
        lines += dropout_section([result_row(r) for r in records])
    lines += time_section(study_json, records, extra_times or {})
    if figures:
        lines.append("## Figures\n")
        for fig in figures:
            lines.append(f"![{Path(fig).stem}]({fig})\n")
    lines.append(
        "## Method notes\n\n"
        "- Mean ± sd over seeds uses the sample sd (ddof = 1). Welch's t: `scipy.stats.ttest_ind(equal_var=False)`; "
        "chi-square: `scipy.stats.chi2_contingency` (Yates-corrected on 2×2 tables); Wilson intervals: "
        "`scipy.stats.binomtest(k, n).proportion_ci(method='wilson')`.\n"
        "- Two samples without variance: p = 1 if their means are equal, else 0. A chi-square table with fewer than two "
        "non-empty outcome columns (e.g. every episode hit a wall in both cells) gets p = 1, as the paper prints.\n"
        "- Pooled per-episode tests count a seed's episodes as independent, which overstates significance when seeds "
        "differ a lot; the per-seed columns (n = seeds) are the conservative reading.\n"
        "- All numbers are in `results.csv` (one row per run) and in the run folders under `runs/`.\n"
    )
    return "\n".join(lines)


def write_report(path: Path, text: str) -> Path:
    """Write report.md atomically, every line :func:`~infra.names.printable`: the names it quotes
    come from files, and an escape code in one reached the terminal of whoever ran ``cat``."""
    atomic_write_text(path, "\n".join(printable(line) for line in text.split("\n")))
    return path


def _seed_counts(cells: list[CellResults], algos: list[str], seeds: int) -> str:
    """How many seeds each algorithm cell has: ``3 seeds``, or, where an entry sets its own
    (``{algo: ddqna, seeds: 5}``), ``3 seeds (5 for ddqna, ddqna obs=onehot)``; the most any
    maze has of the runs found, ``seeds`` when there are none."""
    per_cell = {algo: max((c.seeds for c in cells if c.cell == algo), default=seeds) for algo in algos}
    counts = list(per_cell.values())
    common = max(sorted(set(counts)), key=counts.count, default=seeds)  # the most frequent; ties: the fewest
    others: dict[int, list[str]] = {}
    for algo, count in per_cell.items():
        if count != common:
            others.setdefault(count, []).append(algo)
    text = f"{common} seed{'s' if common != 1 else ''}"
    if others:
        text += " (" + "; ".join(f"{n} for {', '.join(names)}" for n, names in sorted(others.items())) + ")"
    return text
