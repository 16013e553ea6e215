"""The report's ``ablation-p`` section: the paper's Tables 2 and 3, DDQNA's A* probability p."""

from __future__ import annotations

import math

from agents.learning.algorithms import PAPER_METHOD
from agents.study import paper_numbers as paper
from agents.study.report.index import GOAL, CellIndex, cell_value
from agents.study.report.markdown import finite, num, pm, pval, table, with_paper
from agents.study.stats import goal_chi_square, mean_sd, welch_t


def ablation_tables(index: CellIndex) -> list[str]:
    """Tables 2 and 3: DDQNA's test goal rate per maze and p, over the mazes, and p = 0.5 against the rest."""
    # DDQNA cells by p: a grid value, or the default p = 0.5 of a plain ddqna cell
    by_p: dict[float, str] = {}
    for label in index.labels:
        cell = next(c for c in index.cells if c.cell == label)
        if cell.algo != PAPER_METHOD or set(cell.params) - {"guidance_p"}:
            continue
        p = float(cell.params.get("guidance_p", cell.runs[0].config.get("guidance_p", 0.5)))
        by_p.setdefault(p, label)
    if len(by_p) < 2:
        return ["*The ablation tables need DDQNA cells with at least two values of p.*\n"]
    ps = sorted(by_p)
    goal = GOAL.test
    out = [
        "### Table 2-like: test reached goal (%) per maze and p\n",
        "Mean ± sd over seeds; the paper's single run in parentheses.\n",
    ]
    rows = []
    per_p: dict[float, list[float]] = {p: [] for p in ps}
    for maze in index.mazes:
        row = [maze]
        for p in ps:
            mean, sd = cell_value(index.get(maze, by_p[p]), goal)
            if finite(mean):
                per_p[p].append(mean)
            row.append(with_paper(pm(mean, sd, 1), paper.lookup(paper.TABLE2, maze, p)))
        rows.append(row)
    out.append(table(["Maze"] + [f"p = {p:g}" for p in ps], rows) + "\n")
    out.append("### Table 3-like: test goal rate over all mazes\n")
    out.append("Mean and sample sd across mazes of each maze's mean over seeds (paper in parentheses).\n")
    complete = len(index.mazes) == 8 and all(m in paper.TABLE2 for m in index.mazes)
    rows = [
        ["Reached goal mean"]
        + [
            with_paper(num(mean_sd(per_p[p])[0], 1), paper.TABLE3["mean"].get(p) if complete else None, 1)
            for p in ps
        ],
        ["Reached goal sd"]
        + [
            with_paper(num(mean_sd(per_p[p])[1], 1), paper.TABLE3["sd"].get(p) if complete else None, 1)
            for p in ps
        ],
    ]
    out.append(table(["Metric"] + [f"p = {p:g}" for p in ps], rows) + "\n")
    means = {p: mean_sd(per_p[p])[0] for p in ps}
    best = max(means, key=lambda p: means[p] if finite(means[p]) else -1)
    out.append(f"Highest mean test goal rate over mazes: p = {best:g} ({num(means[best], 1)} %).\n")
    if 0.5 in by_p:
        out.append("### p = 0.5 against the other values\n")
        out.append("Chi-square on pooled test goals and Welch's t on per-seed goal rates, per maze.\n")
        rows = []
        for maze in index.mazes:
            ref = index.get(maze, by_p[0.5])
            if ref is None:
                continue
            for p in ps:
                other = index.get(maze, by_p[p])
                if p == 0.5 or other is None:
                    continue
                (ka, na), (kb, nb) = ref.goals(), other.goals()
                seeds = welch_t(
                    [r.test["goal_rate"] for r in ref.runs], [r.test["goal_rate"] for r in other.runs]
                )
                rows.append(
                    [
                        maze,
                        f"p = {p:g}",
                        f"{num(100 * ka / na if na else math.nan, 1)} vs {num(100 * kb / nb if nb else math.nan, 1)}",
                        pval(goal_chi_square(ka, na, kb, nb).p),
                        pval(seeds.p),
                    ]
                )
        out.append(
            table(
                ["Maze", "Against", "Goal % (0.5 vs other)", "χ² goal", "Seeds"],
                rows,
                ["l", "l", "r", "r", "r"],
            )
            + "\n"
        )
    out.append("### Training goal rate per maze and p\n")
    rows = [
        [maze] + [pm(*cell_value(index.get(maze, by_p[p]), GOAL.train), 1) for p in ps]
        for maze in index.mazes
    ]
    out.append(table(["Maze"] + [f"p = {p:g}" for p in ps], rows) + "\n")
    return out
