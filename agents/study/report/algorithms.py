"""The report's ``algorithms`` section: the paper's Tables 6, 7, 9 and 10 and their tests.

Per maze, visited cells %, steps, time and goal % for every algorithm, ours as mean ± sd over
seeds with the paper's value in parentheses; the DDQNA / DDQN* ratio; goal rates with Wilson
95 % intervals; DDQNA against every other algorithm (chi-square on goals, Welch's t on steps,
visited cells and time); Tables 9–10 (total reward, DDQN* vs DDQNA).
"""

from __future__ import annotations

import math

import numpy as np

from agents.learning.algorithms import GUIDANCE_PAIR
from agents.study import paper_numbers as paper
from agents.study.report.index import GOAL, METRICS, CellIndex, Metric, cell_value
from agents.study.report.markdown import (
    ALPHA,
    DASH,
    display,
    finite,
    interval,
    num,
    pm,
    pval,
    table,
    with_paper,
)
from agents.study.results import compare_cells
from agents.study.stats import mean_sd, wilson

#: the paper's A* ablation: its method with A* guidance, and without
GUIDED, UNGUIDED = GUIDANCE_PAIR


def _ratio(a: float | None, b: float | None, up: bool) -> float:
    """DDQNA (a) over DDQN* (b) the paper's way; NaN when either is missing or the divisor is 0."""
    if not (finite(a) and finite(b)) or not (b if up else a):
        return math.nan
    return a / b if up else b / a


def _metric_row(index: CellIndex, maze: str, metric: Metric, phase: str, has_ratio: bool) -> list[str]:
    """One maze's row of one metric: every cell's mean ± sd over seeds (the paper's value beside)."""
    paper_table = paper.TABLE7 if phase == "test" else paper.TABLE6
    getter = metric.test if phase == "test" else metric.train
    row = [maze if metric.key == "visited" else "", metric.label]
    means = {}
    for label in index.labels:
        cell = index.get(maze, label)
        mean, sd = cell_value(cell, getter)
        means[label] = mean
        theirs = (
            paper.lookup(paper_table, maze, label, metric.key)
            if cell is not None and " " not in label
            else None
        )
        row.append(with_paper(pm(mean, sd, metric.digits), theirs) if cell is not None else DASH)
    if has_ratio:
        ratio = _ratio(means.get(GUIDED), means.get(UNGUIDED), metric.ratio_up)
        row.append(with_paper(num(ratio), paper.lookup(paper_table, maze, "ratio", metric.key)))
    return row


def algorithm_tables(index: CellIndex) -> list[str]:
    """Tables 7 and 6: per maze and metric, every cell's test (then training) results."""
    out: list[str] = []
    labels = index.labels
    has_ratio = GUIDED in labels and UNGUIDED in labels
    for phase, table_no in (("test", 7), ("train", 6)):
        what = "test episodes after training (ε = 0, no A*)" if phase == "test" else "training episodes"
        out.append(f"### Table {table_no}-like: {phase} results per maze\n")
        out.append(
            f"Each entry is the mean ± sd over seeds of a run's average over all its {what}; "
            f"the paper's single-run value is in parentheses."
            + (
                " *Ratio* is DDQNA over DDQN* the paper's way (visited and goal: DDQNA / DDQN*; steps and time: DDQN* / DDQNA)."
                if has_ratio
                else ""
            )
            + "\n"
        )
        header = ["Maze", "Metric"] + [display(label) for label in labels] + (["Ratio"] if has_ratio else [])
        rows = [
            _metric_row(index, maze, metric, phase, has_ratio) for maze in index.mazes for metric in METRICS
        ]
        out.append(table(header, rows, ["l", "l"] + ["r"] * (len(header) - 2)) + "\n")
    return out


def across_mazes(index: CellIndex) -> list[str]:
    """Mean and sd over mazes of the test goal rate; who leads on how many mazes."""
    out = ["### Over all mazes\n"]
    best: dict[str, int] = {label: 0 for label in index.labels}
    for maze in index.mazes:
        means = {label: cell_value(index.get(maze, label), GOAL.test)[0] for label in index.labels}
        top = max((m for m in means.values() if finite(m)), default=math.nan)
        for label, m in means.items():
            if finite(m) and math.isclose(m, top):
                best[label] += 1
    rows = []
    for label in index.labels:
        per_maze = [cell_value(index.get(m, label), GOAL.test)[0] for m in index.mazes]
        per_maze = [v for v in per_maze if finite(v)]
        mean, sd = mean_sd(per_maze)
        paper_goals = [paper.lookup(paper.TABLE7, m, label, "goal") for m in index.mazes]
        paper_goals = [g for g in paper_goals if g is not None]
        theirs_mean = (
            float(np.mean(paper_goals)) if len(paper_goals) == len(index.mazes) and " " not in label else None
        )
        theirs_sd = (
            paper.TEST_GOAL_SD_ACROSS_ENVS.get(label)
            if theirs_mean is not None and len(index.mazes) == 8
            else None
        )
        rows.append(
            [
                display(label),
                with_paper(num(mean, 1), theirs_mean, 1),
                with_paper(num(sd, 1), theirs_sd, 1),
                f"{best[label]} of {len(index.mazes)}",
            ]
        )
    out.append(
        "Test goal rate (%) over mazes: the mean and the sd across mazes of each maze's mean over seeds "
        "(paper in parentheses; its sd is the population sd of Section 4.2). *Best on* counts the mazes "
        "where the algorithm's mean test goal rate is the highest (ties count for each).\n"
    )
    out.append(table(["Algorithm", "Mean goal %", "Sd across mazes", "Best on"], rows) + "\n")
    return out


def wilson_table(index: CellIndex) -> list[str]:
    """Pooled test goal rates per maze and cell with their Wilson 95 % intervals."""
    out = [
        "### Test goal rate with Wilson 95 % intervals\n",
        "Goal episodes over all test episodes of the cell's seeds, in %, with the Wilson score interval.\n",
    ]
    rows = []
    for maze in index.mazes:
        row = [maze]
        for label in index.labels:
            cell = index.get(maze, label)
            if cell is None:
                row.append(DASH)
                continue
            k, n = cell.goals()
            lo, hi = wilson(k, n)
            row.append(f"{100 * k / n:.1f} {interval(lo, hi, 1, 100)}" if n else DASH)
        rows.append(row)
    out.append(table(["Maze"] + [display(label) for label in index.labels], rows) + "\n")
    return out


def reference_tests(index: CellIndex, reference: str) -> list[str]:
    """``reference`` against every other cell, per maze: chi-square on goals, Welch's t on the rest."""
    others = [label for label in index.labels if label != reference]
    if reference not in index.labels or not others:
        return []
    out = [
        f"### Significance: {display(reference)} against each algorithm\n",
        "Test episodes pooled over seeds. *Goal %* is reference vs other. χ²: chi-square on goal / not goal "
        "(2×2, Yates-corrected). *Seeds*: Welch's t on the per-seed goal rates (n = seeds each; the honest "
        "test when episodes of one seed are not independent). Welch's t on steps, visited cells and time per "
        f"episode. Bold: p < {ALPHA}.\n",
    ]
    rows = []
    wins = sig = 0
    for maze in index.mazes:
        ref = index.get(maze, reference)
        if ref is None:
            continue
        for label in others:
            other = index.get(maze, label)
            if other is None:
                continue
            tests = compare_cells(ref, other)
            (ka, na), (kb, nb) = ref.goals(), other.goals()
            ra, rb = (100 * ka / na if na else math.nan), (100 * kb / nb if nb else math.nan)
            rows.append(
                [
                    maze,
                    display(label),
                    f"{num(ra, 1)} vs {num(rb, 1)}",
                    pval(tests["goal"].p),
                    pval(tests["goal_seeds"].p),
                    pval(tests["steps"].p),
                    pval(tests["visited_pct"].p),
                    pval(tests["seconds"].p),
                ]
            )
            if label == UNGUIDED and reference == GUIDED:
                wins += ra > rb
                sig += ra > rb and tests["goal"].p < ALPHA
    out.append(
        table(
            ["Maze", "Against", "Goal %", "χ² goal", "Seeds", "Steps", "Visited", "Time"],
            rows,
            ["l", "l"] + ["r"] * 6,
        )
        + "\n"
    )
    if reference == GUIDED and UNGUIDED in others:
        n = sum(1 for m in index.mazes if index.get(m, GUIDED) and index.get(m, UNGUIDED))
        out.append(
            f"DDQNA's test goal rate is above DDQN*'s on {wins} of {n} mazes, significantly (χ², p < {ALPHA}) on {sig}.\n"
        )
    return out


def reward_tables(index: CellIndex) -> list[str]:
    """Tables 9 and 10: DDQN* and DDQNA's mean episode return in training and in the test."""
    if GUIDED not in index.labels or UNGUIDED not in index.labels:
        return []
    out = [
        "### Tables 9–10-like: average total reward per episode, DDQN* vs DDQNA\n",
        "Mean ± sd over seeds of a run's mean episode return (shaped reward); paper in parentheses.\n",
    ]
    rows = []
    for maze in index.mazes:
        a, b = index.get(maze, UNGUIDED), index.get(maze, GUIDED)
        if a is None or b is None:
            continue
        row = [maze]
        for cell, algo, src, get in (
            (a, UNGUIDED, paper.TABLE9, lambda r: r.train_mean("reward")),
            (b, GUIDED, paper.TABLE9, lambda r: r.train_mean("reward")),
            (a, UNGUIDED, paper.TABLE10, lambda r: r.test.get("reward_mean")),
            (b, GUIDED, paper.TABLE10, lambda r: r.test.get("reward_mean")),
        ):
            row.append(with_paper(pm(*cell_value(cell, get), 1), paper.lookup(src, maze, algo)))
        rows.append(row)
    out.append(table(["Maze", "Train DDQN*", "Train DDQNA", "Test DDQN*", "Test DDQNA"], rows) + "\n")
    return out


def algorithms_section(index: CellIndex) -> list[str]:
    """The whole ``algorithms`` section, DDQNA as the reference of the tests."""
    return (
        algorithm_tables(index)
        + across_mazes(index)
        + wilson_table(index)
        + reference_tests(index, GUIDED)
        + reward_tables(index)
    )
