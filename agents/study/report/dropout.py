"""The report's section on the test with dropout left on: Table 7 three ways.

For a study whose config asks for ``test_modes: [dropout]``: per DQN-family cell and maze, the
greedy test goal rate, the rate of the same network acting with its training dropout left on
(same test seeds), and the paper's Table 7 value, with

- dropout on against the paper: χ² on goal / not goal, our pooled test episodes against the
  paper's 100 (its rate × 100), and a one-sample t over the seeds' rates against the paper's
  single value (Welch's two-sample t needs a spread on both sides; the paper gives one run);
- dropout on against greedy: χ² on the pooled episodes and a paired t over seeds (one network
  per seed, tested both ways).

The mean row takes each seed's mean over the mazes (for the sequential protocol a seed is one
agent's whole chain).
"""

from __future__ import annotations

import math
from collections import defaultdict
from typing import Any

import numpy as np
from scipy import stats as scipy_stats

from agents.learning.algorithms import is_dqn, report_order
from agents.study.paper_numbers import TABLE7, lookup
from agents.study.report.markdown import DASH, display, pm, pval, table
from agents.study.stats import goal_chi_square, mean_sd

PAPER_EPISODES = 100


def _cells(rows: list[dict[str, Any]]) -> dict[tuple[str, str], dict[int, dict[str, Any]]]:
    """(cell, maze) -> seed -> row, for DQN-family runs with a dropout test."""
    out: dict[tuple[str, str], dict[int, dict[str, Any]]] = defaultdict(dict)
    for row in rows:
        if is_dqn(row["algo"]) and row.get("dropout_goal_rate") is not None:
            out[(row["cell"], row["maze"])][int(row["seed"])] = row
    return out


def _paired_p(a: list[float], b: list[float]) -> float:
    """Paired t over seeds (nan when fewer than 2 or no spread in the differences)."""
    diff = np.asarray(a) - np.asarray(b)
    if len(diff) < 2 or np.allclose(diff, diff[0]):
        return 1.0 if len(diff) >= 2 and np.allclose(diff, 0) else math.nan
    return float(scipy_stats.ttest_rel(a, b).pvalue)


def _one_sample_p(values: list[float], target: float) -> float:
    """One-sample t of the seeds' values against one number (nan when they do not vary)."""
    if len(values) < 2 or np.allclose(values, values[0]):
        return math.nan
    return float(scipy_stats.ttest_1samp(values, target).pvalue)


def _goals(runs: dict[int, dict[str, Any]], key: str) -> tuple[int, int]:
    episodes = sum(int(r["test_episodes"]) for r in runs.values())
    goals = sum(round(float(r[key]) * int(r["test_episodes"])) for r in runs.values())
    return goals, episodes


def dropout_section(rows: list[dict[str, Any]]) -> list[str]:
    """Markdown blocks from results.csv rows: per DQN-family cell a mean row and one row per maze,
    greedy / dropout on / the paper."""
    cells = _cells(rows)
    names = {c for c, _ in cells}
    ordered = report_order(names)
    mazes = sorted({m for _, m in cells})
    blocks = []
    for cell in ordered:
        algo = cell.split(" ")[0]
        rows, per_seed = [], {"greedy": defaultdict(list), "dropout": defaultdict(list)}
        papers = []
        for maze in mazes:
            runs = cells.get((cell, maze))
            if not runs:
                continue
            greedy = [100 * float(r["test_goal_rate"]) for r in runs.values()]
            dropout = [100 * float(r["dropout_goal_rate"]) for r in runs.values()]
            for seed, r in runs.items():
                per_seed["greedy"][seed].append(100 * float(r["test_goal_rate"]))
                per_seed["dropout"][seed].append(100 * float(r["dropout_goal_rate"]))
            paper = lookup(TABLE7, maze, algo, "goal")
            g_drop, n_drop = _goals(runs, "dropout_goal_rate")
            g_greedy, n_greedy = _goals(runs, "test_goal_rate")
            if paper is not None:
                papers.append(float(paper))
                chi_paper = goal_chi_square(g_drop, n_drop, round(float(paper)), PAPER_EPISODES).p
                t_paper = _one_sample_p(dropout, float(paper))
            else:
                chi_paper = t_paper = math.nan
            rows.append(
                [
                    maze,
                    f"{pm(*mean_sd(greedy), 1)}",
                    f"{pm(*mean_sd(dropout), 1)}",
                    DASH if paper is None else f"{float(paper):.1f}",
                    pval(chi_paper),
                    pval(t_paper),
                    pval(goal_chi_square(g_drop, n_drop, g_greedy, n_greedy).p),
                    pval(_paired_p(dropout, greedy)),
                ]
            )
        complete = {
            mode: [float(np.mean(v)) for v in seeds.values() if len(v) == len(rows)]
            for mode, seeds in per_seed.items()
        }
        paper_mean = float(np.mean(papers)) if len(papers) == len(rows) and papers else None
        rows.insert(
            0,
            [
                f"**mean of {len(rows)}**",
                f"**{pm(*mean_sd(complete['greedy']), 1)}**",
                f"**{pm(*mean_sd(complete['dropout']), 1)}**",
                DASH if paper_mean is None else f"**{paper_mean:.1f}**",
                DASH,
                pval(_one_sample_p(complete["dropout"], paper_mean)) if paper_mean is not None else DASH,
                DASH,
                pval(_paired_p(complete["dropout"], complete["greedy"])),
            ],
        )
        seeds = len(complete["greedy"])
        blocks.append(f"### {display(cell)} ({seeds} seeds)\n")
        blocks.append(
            table(
                [
                    "Maze",
                    "Greedy",
                    "Dropout on",
                    "Paper",
                    "χ² p vs paper",
                    "t p vs paper",
                    "χ² p vs greedy",
                    "paired t p vs greedy",
                ],
                rows,
                ["l"] + ["r"] * 7,
            )
        )
        blocks.append("")
    head = (
        "Test goal rate (%), mean ± sd over seeds, 100 test episodes per run on the run's own test seed. "
        "*Greedy*: argmax Q with dropout off (the primary figure). *Dropout on*: the same network acting with "
        "its training dropout (p = 0.1) left on, masks drawn from the test seed. *Paper*: Table 7 (one run). "
        "χ² tests goal / not goal on the pooled episodes (the paper's as 100 episodes); *t p vs paper* is a "
        "one-sample t of the seeds' rates against the paper's value; *paired t* pairs each seed's two tests of "
        "one network. A dash: no value; p = — where the seeds do not vary.\n"
    )
    return [head, *blocks]
