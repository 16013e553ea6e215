"""The two training protocols side by side: the paper's sequential one (Section 4.1) and every
maze from scratch, cell by cell and maze by maze, with significance tests between them.

Read from the two studies' ``results.csv``. Per maze: the test goal rate (mean ± sd over
seeds) under each protocol, chi-square on the pooled test episodes and Welch's t on the
per-seed goal rates. Over the mazes: Welch's t on each seed's mean over the mazes (for the
sequential protocol a seed is one agent's whole chain, the unit that is independent).

``python -m agents.study.protocols SEQUENTIAL_DIR INDEPENDENT_DIR [--out FILE.md]``
"""

from __future__ import annotations

import argparse
import sys
from collections import defaultdict
from pathlib import Path
from typing import Any

import numpy as np

from agents.learning.algorithms import report_order
from agents.study.report.markdown import DASH, display, num, pm, pval, table
from agents.study.results import read_results
from agents.study.stats import goal_chi_square, mean_sd, welch_t
from infra.fileio import atomic_write_text


def _by_cell(rows: list[dict[str, Any]]) -> dict[tuple[str, str], dict[int, tuple[int, int]]]:
    """(cell, maze) -> seed -> (test goals, test episodes)."""
    out: dict[tuple[str, str], dict[int, tuple[int, int]]] = defaultdict(dict)
    for row in rows:
        episodes = int(row["test_episodes"] or 0)
        goals = round(float(row["test_goal_rate"] or 0) * episodes)
        out[(row["cell"], row["maze"])][int(row["seed"])] = (goals, episodes)
    return out


def _rate(results: dict[int, tuple[int, int]]) -> list[float]:
    return [100.0 * g / n for g, n in results.values() if n]


def _fmt(values: list[float]) -> str:
    return pm(*mean_sd(values), 1)


def comparison(sequential_dir: Path, independent_dir: Path) -> str:
    """Markdown: per cell, one row per maze and a mean row, sequential against independent."""
    seq, ind = _by_cell(read_results(sequential_dir)), _by_cell(read_results(independent_dir))
    cells = {c for c, _ in seq} | {c for c, _ in ind}
    ordered = report_order(cells)
    mazes = sorted({m for _, m in seq} | {m for _, m in ind})
    rows = []
    summary = []
    for cell in ordered:
        seed_means: dict[str, dict[int, list[float]]] = {"seq": defaultdict(list), "ind": defaultdict(list)}
        for maze in mazes:
            a, b = seq.get((cell, maze), {}), ind.get((cell, maze), {})
            if not a and not b:
                continue
            for key, results in (("seq", a), ("ind", b)):
                for seed, (g, n) in results.items():
                    if n:
                        seed_means[key][seed].append(100.0 * g / n)
            ga, na = sum(g for g, _ in a.values()), sum(n for _, n in a.values())
            gb, nb = sum(g for g, _ in b.values()), sum(n for _, n in b.values())
            chi = goal_chi_square(ga, na, gb, nb) if na and nb else None
            seeds = welch_t(_rate(a), _rate(b))
            rows.append(
                [
                    display(cell),
                    maze,
                    f"{_fmt(_rate(a))} (n={len(a)})",
                    f"{_fmt(_rate(b))} (n={len(b)})",
                    pval(chi.p) if chi else DASH,
                    pval(seeds.p),
                ]
            )
        complete = {
            key: [float(np.mean(v)) for v in means.values() if len(v) == len(mazes)]
            for key, means in seed_means.items()
        }
        test = welch_t(complete["seq"], complete["ind"])
        summary.append(
            [
                display(cell),
                f"{_fmt(complete['seq'])} (n={len(complete['seq'])})",
                f"{_fmt(complete['ind'])} (n={len(complete['ind'])})",
                num(np.mean(complete["seq"]) - np.mean(complete["ind"]), 1)
                if complete["seq"] and complete["ind"]
                else DASH,
                pval(test.p),
            ]
        )
    out = [
        "Test goal rate (%), mean ± sd over seeds, greedy test episodes (epsilon 0, no A*). *χ²*: goal / not goal "
        "on the pooled test episodes; *seeds*: Welch's t on the per-seed goal rates. The mean row takes each "
        "seed's mean over all the mazes (a sequential seed is one agent through them all).\n",
        table(
            ["Cell", "Mean over mazes, sequential", "independent", "difference", "Welch p (seeds)"],
            summary,
        ),
        "",
        table(["Cell", "Maze", "Sequential", "Independent", "χ² p", "Seeds p"], rows, ["l", "l"] + ["r"] * 4),
    ]
    return "\n".join(out) + "\n"


def main(argv: list[str] | None = None) -> int:
    """Print (and optionally write) the comparison."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sequential")
    parser.add_argument("independent")
    parser.add_argument("--out", default=None)
    args = parser.parse_args(argv)
    text = comparison(Path(args.sequential), Path(args.independent))
    print(text, end="")
    if args.out:
        atomic_write_text(args.out, text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
