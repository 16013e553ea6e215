"""The report's ``scalability`` section: the paper's Tables 11 and 12, mazes 9–11 with 1, 2, 3 obstacles."""

from __future__ import annotations

import math

from agents.learning.algorithms import PAPER_METHOD
from agents.study import paper_numbers as paper
from agents.study.report.index import CellIndex
from agents.study.report.markdown import DASH, display, interval, num, pm, pval, table
from agents.study.results import CellResults
from agents.study.stats import goal_chi_square, mean_ci, mean_sd, proportion_sd, welch_t, wilson


def _episode_stats(cell: CellResults, key: str, digits: int) -> str:
    values = cell.pooled(key)
    mean, sd = mean_sd(values)
    lo, hi = mean_ci(values)
    return f"{pm(mean, sd, digits)} {interval(lo, hi, digits)}"


def scalability_tables(index: CellIndex) -> list[str]:
    """Tables 11 and 12 for every cell: each obstacle series, and its fewest against most obstacles."""
    out: list[str] = []
    # the mazes of an obstacle series (env-09-k1, -k2, ...); every maze when there is none
    series = [c for c in index.cells if c.series != c.maze] or list(index.cells)
    for label in dict.fromkeys(c.cell for c in series):
        cells = [c for c in series if c.cell == label]
        names = list(dict.fromkeys(c.series for c in cells))
        out += _table11(label, cells, names) + _table12(label, cells, names)
    return out


def _table11(label: str, cells: list[CellResults], names: list[str]) -> list[str]:
    """Table 11: one cell on every maze of each obstacle series, ours then the paper's row."""
    out: list[str] = []
    out.append(f"### Table 11-like: {display(label)} across maze sizes and obstacle counts\n")
    out.append(
        "Per-episode test values pooled over seeds: mean ± sd [95 % t interval]; goal: rate % [Wilson 95 %]. "
        "The paper's row (one run, 100 episodes) follows ours.\n"
    )
    rows = []
    for series_name in names:
        for cell in sorted((c for c in cells if c.series == series_name), key=lambda c: c.obstacles):
            k, n = cell.goals()
            lo, hi = wilson(k, n)
            size = f"{series_name} ({cell.runs[0].shape[0]}×{cell.runs[0].shape[1]})"
            rows.append(
                [
                    size,
                    str(cell.obstacles),
                    "ours",
                    _episode_stats(cell, "visited_pct", 2),
                    _episode_stats(cell, "steps", 2),
                    _episode_stats(cell, "seconds", 4),
                    f"{num(100 * k / n if n else math.nan, 1)} {interval(lo, hi, 1, 100)}",
                ]
            )
            theirs = (
                paper.TABLE11.get(cell.maze) if label == PAPER_METHOD else None
            )  # the paper's Table 11 is DDQNA's
            if theirs:
                rows.append(
                    [
                        "",
                        "",
                        "paper",
                        *(
                            f"{m:.2f} ± {s:.2f} [{a:.2f}, {b:.2f}]"
                            for m, s, a, b in (theirs["visited"], theirs["steps"], theirs["seconds"])
                        ),
                        f"{theirs['goal'][0]:.1f} [{theirs['goal'][1]:.1f}, {theirs['goal'][2]:.1f}]",
                    ]
                )
    out.append(
        table(
            [
                "Maze",
                "Obstacles",
                "",
                "Visited cells (%)",
                "Average steps",
                "Time (s)",
                "Reached goal (%)",
            ],
            rows,
            ["l", "r", "l", "r", "r", "r", "r"],
        )
        + "\n"
    )
    return out


def _table12(label: str, cells: list[CellResults], names: list[str]) -> list[str]:
    """Table 12: one cell on each series' fewest against its most obstacles."""
    out: list[str] = []
    out.append(f"### Table 12-like: {display(label)}, fewest against most obstacles\n")
    out.append(
        "Mean ± sd of the pooled test episodes (goal: rate ± its binomial standard error, as the paper prints it). "
        "p: Welch's t (the paper used Student's t) for continuous metrics, chi-square for goals.\n"
    )
    rows = []
    for series_name in names:
        ladder = sorted((c for c in cells if c.series == series_name), key=lambda c: c.obstacles)
        if len(ladder) < 2:
            continue
        lo_c, hi_c = ladder[0], ladder[-1]
        theirs = (
            paper.TABLE12.get(series_name)
            if (lo_c.obstacles, hi_c.obstacles) == (1, 3) and label == PAPER_METHOD
            else None
        )
        for key, metric, digits in (
            ("visited_pct", "visited", 2),
            ("steps", "steps", 2),
            ("seconds", "seconds", 4),
        ):
            a, b = lo_c.pooled(key), hi_c.pooled(key)
            p = welch_t(a, b).p
            row = [
                series_name if key == "visited_pct" else "",
                {"visited": "Visited cells (%)", "steps": "Average steps", "seconds": "Time (s)"}[metric],
                pm(*mean_sd(a), digits),
                pm(*mean_sd(b), digits),
                pval(p),
            ]
            t = theirs[metric] if theirs else None
            row += (
                [f"{t[0]:.2f} ± {t[1]:.2f}", f"{t[2]:.2f} ± {t[3]:.2f}", f"{t[4]:.4f}"] if t else [DASH] * 3
            )
            rows.append(row)
        (ka, na), (kb, nb) = lo_c.goals(), hi_c.goals()
        row = [
            "",
            "Reached goal (%)",
            pm(100 * ka / na, 100 * proportion_sd(ka, na), 2) if na else DASH,
            pm(100 * kb / nb, 100 * proportion_sd(kb, nb), 2) if nb else DASH,
            pval(goal_chi_square(ka, na, kb, nb).p),
        ]
        t = theirs["goal"] if theirs else None
        row += [f"{t[0]:.2f} ± {t[1]:.2f}", f"{t[2]:.2f} ± {t[3]:.2f}", f"{t[4]:.4f}"] if t else [DASH] * 3
        rows.append(row)
    if rows:
        lo_k = min(c.obstacles for c in cells)
        hi_k = max(c.obstacles for c in cells)

        def n_obstacles(k: int) -> str:
            return f"{k} obstacle{'s' if k != 1 else ''}"

        out.append(
            table(
                [
                    "Maze",
                    "Metric",
                    n_obstacles(lo_k),
                    n_obstacles(hi_k),
                    "p",
                    f"paper {lo_k}",
                    f"paper {hi_k}",
                    "paper p",
                ],
                rows,
                ["l", "l"] + ["r"] * 6,
            )
            + "\n"
        )
    else:
        out.append("*Needs at least two obstacle counts of one maze family.*\n")
    return out
