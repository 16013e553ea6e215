"""A study's ``report.md`` in the paper's table layouts, and its figures in ``plots/``.

Sections, chosen by the config's ``tables``:

- ``algorithms`` — Tables 6 (training) and 7 (test): per maze, visited cells %, steps, time
  and goal % for every algorithm, ours as mean ± sd over seeds with the paper's value in
  parentheses; the DDQNA / DDQN* ratio; goal rates with Wilson 95 % intervals; DDQNA against
  every other algorithm (chi-square on goals, Welch's t on steps, visited cells and time);
  Tables 9–10 (total reward, DDQN* vs DDQNA).
- ``ablation-p`` — Tables 2 and 3: DDQNA's test goal % per maze and p, and over mazes.
- ``scalability`` — Tables 11 and 12: DDQNA on mazes 9–11 with 1, 2, 3 obstacles.
- ``reward-shaping`` — Table 13: DDQN against DDQN*.

Plus the study's wall time and where it went, and the figures. Figures: ``learning-<maze>.png``
(training goal rate against episode, mean over seeds with a ±1 sd band, per cell),
``goal-rates.png`` (train and test goal rate bars per maze and cell, sd over seeds as error
bars, the paper's value as a marker) and ``paths-<cell>.png`` (one test path per maze, like
the paper's Figures 5–6; drawn by the app command, see ``plot_path_panels`` for the fallback).
"""

from __future__ import annotations

import math
import os
import time
from pathlib import Path
from typing import Any, Callable, Iterable

import numpy as np

from agents.study import paper_numbers as paper
from agents.study.stats import (
    COLLISIONS,
    Cell,
    RunRecord,
    chi_square,
    compare_cells,
    goal_chi_square,
    mean_ci,
    mean_sd,
    proportion_sd,
    welch_t,
    wilson,
)
from sim.fileio import atomic_write_stream, atomic_write_text
from sim.names import safe_component

DISPLAY = {"a2c": "A2C", "ppo": "PPO", "ddqn": "DDQN", "ddqn-star": "DDQN*", "ddqna": "DDQNA"}
ALPHA = 0.05
DASH = "—"


# ---------------------------------------------------------------------------- formatting


def display(cell: str) -> str:
    """``ddqna p=0.25`` -> ``DDQNA p=0.25``."""
    algo, _, rest = cell.partition(" ")
    return DISPLAY.get(algo, algo) + (f" {rest}" if rest else "")


def _finite(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def num(value: Any, digits: int = 2) -> str:
    """A number with ``digits`` decimals, or a dash."""
    return f"{value:.{digits}f}" if _finite(value) else DASH


def pm(mean: float, sd: float, digits: int = 2) -> str:
    """``mean ± sd`` (just the mean when sd is undefined)."""
    if not _finite(mean):
        return DASH
    return f"{mean:.{digits}f} ± {sd:.{digits}f}" if _finite(sd) else f"{mean:.{digits}f}"


def with_paper(ours: str, theirs: Any, digits: int | None = None) -> str:
    """``ours (paper)``, the paper's value as printed (or to ``digits`` decimals when it is
    derived); just ours when the paper has no value."""
    if theirs is None:
        return ours
    if not _finite(theirs):
        return f"{ours} ({theirs})"
    return f"{ours} ({theirs:.{digits}f})" if digits is not None else f"{ours} ({theirs:.8g})"


def pval(p: float) -> str:
    """A p-value, bold when significant at ALPHA."""
    if not _finite(p):
        return DASH
    text = "< 0.001" if p < 0.001 else f"{p:.3f}"
    return f"**{text}**" if p < ALPHA else text


def interval(lo: float, hi: float, digits: int = 1, scale: float = 1.0) -> str:
    """``[lo, hi]``."""
    if not (_finite(lo) and _finite(hi)):
        return DASH
    return f"[{lo * scale:.{digits}f}, {hi * scale:.{digits}f}]"


def table(header: list[str], rows: list[list[str]], align: list[str] | None = None) -> str:
    """A GitHub-flavoured markdown table."""
    align = align or ["l"] + ["r"] * (len(header) - 1)
    marks = {"l": ":---", "r": "---:", "c": ":---:"}
    lines = ["| " + " | ".join(header) + " |", "| " + " | ".join(marks[a] for a in align) + " |"]
    lines += ["| " + " | ".join(str(c).replace("|", "\\|") for c in row) + " |" for row in rows]
    return "\n".join(lines)


def duration(seconds: float) -> str:
    """``1 h 03 min``, ``4 min 12 s`` or ``38.2 s``."""
    if not _finite(seconds):
        return DASH
    if seconds >= 3600:
        return f"{int(seconds // 3600)} h {int(seconds % 3600 // 60):02d} min"
    if seconds >= 60:
        return f"{int(seconds // 60)} min {int(seconds % 60):02d} s"
    return f"{seconds:.1f} s"


# ---------------------------------------------------------------------------- metrics

#: (key, label, test value of a run, train value of a run, digits, paper key)
METRIC_ROWS: list[tuple[str, str, Callable[[RunRecord], float], Callable[[RunRecord], float], int]] = [
    (
        "visited",
        "Visited cells (%)",
        lambda r: r.test.get("visited_pct_mean"),
        lambda r: r.train_mean("visited_pct"),
        2,
    ),
    ("steps", "Average steps", lambda r: r.test.get("steps_mean"), lambda r: r.train_mean("steps"), 2),
    (
        "seconds",
        "Time per episode (s)",
        lambda r: r.test.get("seconds_mean"),
        lambda r: r.train_mean("seconds"),
        4,
    ),
    ("goal", "Reached goal (%)", lambda r: 100 * r.test["goal_rate"], lambda r: 100 * r.train_goal_rate, 1),
]
#: ratio DDQNA over DDQN* the way the paper computes it: higher-is-better metrics a/b, others b/a
_RATIO_UP = {"visited": True, "steps": False, "seconds": False, "goal": True}


class Study:
    """The cells of a study, indexed for the report."""

    def __init__(self, cells: list[Cell]):
        self.cells = cells
        self.mazes = list(dict.fromkeys(c.maze for c in cells))
        self.labels = list(dict.fromkeys(c.cell for c in cells))
        self.by_key = {(c.maze, c.cell): c for c in cells}

    def get(self, maze: str, label: str) -> Cell | None:
        """The cell of ``label`` on ``maze``, if the study has it."""
        return self.by_key.get((maze, label))


def _cell_value(cell: Cell | None, getter: Callable[[RunRecord], float]) -> tuple[float, float]:
    if cell is None:
        return math.nan, math.nan
    return mean_sd(getter(r) for r in cell.runs)


# ---------------------------------------------------------------------------- sections


def _algorithm_tables(study: Study) -> list[str]:
    out: list[str] = []
    labels = study.labels
    has_ratio = "ddqna" in labels and "ddqn-star" in labels
    for phase, table_no, paper_table in (("test", 7, paper.TABLE7), ("train", 6, paper.TABLE6)):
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
        header = (
            ["Maze", "Metric"] + [display(label_) for label_ in labels] + (["Ratio"] if has_ratio else [])
        )
        rows = []
        for maze in study.mazes:
            for key, label, test_get, train_get, digits in METRIC_ROWS:
                getter = test_get if phase == "test" else train_get
                row = [maze if key == "visited" else "", label]
                means = {}
                for cell_label in labels:
                    cell = study.get(maze, cell_label)
                    mean, sd = _cell_value(cell, getter)
                    means[cell_label] = mean
                    theirs = (
                        paper.lookup(paper_table, maze, cell_label, key)
                        if cell is not None and " " not in cell_label
                        else None
                    )
                    row.append(with_paper(pm(mean, sd, digits), theirs) if cell is not None else DASH)
                if has_ratio:
                    a, b = means.get("ddqna"), means.get("ddqn-star")
                    ratio = (
                        (a / b if _RATIO_UP[key] else b / a)
                        if _finite(a) and _finite(b) and (b if _RATIO_UP[key] else a)
                        else math.nan
                    )
                    row.append(with_paper(num(ratio), paper.lookup(paper_table, maze, "ratio", key)))
                rows.append(row)
        out.append(table(header, rows, ["l", "l"] + ["r"] * (len(header) - 2)) + "\n")
    return out


def _across_mazes(study: Study) -> list[str]:
    """Mean and sd over mazes of the test goal rate; who leads on how many mazes."""
    out = ["### Over all mazes\n"]
    best: dict[str, int] = {label_: 0 for label_ in study.labels}
    for maze in study.mazes:
        means = {
            label_: _cell_value(study.get(maze, label_), METRIC_ROWS[3][2])[0] for label_ in study.labels
        }
        top = max((m for m in means.values() if _finite(m)), default=math.nan)
        for label_, m in means.items():
            if _finite(m) and math.isclose(m, top):
                best[label_] += 1
    rows = []
    for label_ in study.labels:
        per_maze = [_cell_value(study.get(m, label_), METRIC_ROWS[3][2])[0] for m in study.mazes]
        per_maze = [v for v in per_maze if _finite(v)]
        mean, sd = mean_sd(per_maze)
        paper_goals = [paper.lookup(paper.TABLE7, m, label_, "goal") for m in study.mazes]
        paper_goals = [g for g in paper_goals if g is not None]
        theirs_mean = (
            float(np.mean(paper_goals))
            if len(paper_goals) == len(study.mazes) and " " not in label_
            else None
        )
        theirs_sd = (
            paper.TEST_GOAL_SD_ACROSS_ENVS.get(label_)
            if theirs_mean is not None and len(study.mazes) == 8
            else None
        )
        rows.append(
            [
                display(label_),
                with_paper(num(mean, 1), theirs_mean, 1),
                with_paper(num(sd, 1), theirs_sd, 1),
                f"{best[label_]} of {len(study.mazes)}",
            ]
        )
    out.append(
        "Test goal rate (%) over mazes: the mean and the sd across mazes of each maze's mean over seeds "
        "(paper in parentheses; its sd is the population sd of Section 4.2). *Best on* counts the mazes "
        "where the algorithm's mean test goal rate is the highest (ties count for each).\n"
    )
    out.append(table(["Algorithm", "Mean goal %", "Sd across mazes", "Best on"], rows) + "\n")
    return out


def _wilson_table(study: Study) -> list[str]:
    out = [
        "### Test goal rate with Wilson 95 % intervals\n",
        "Goal episodes over all test episodes of the cell's seeds, in %, with the Wilson score interval.\n",
    ]
    rows = []
    for maze in study.mazes:
        row = [maze]
        for label_ in study.labels:
            cell = study.get(maze, label_)
            if cell is None:
                row.append(DASH)
                continue
            k, n = cell.goals()
            lo, hi = wilson(k, n)
            row.append(f"{100 * k / n:.1f} {interval(lo, hi, 1, 100)}" if n else DASH)
        rows.append(row)
    out.append(table(["Maze"] + [display(label_) for label_ in study.labels], rows) + "\n")
    return out


def _reference_tests(study: Study, reference: str) -> list[str]:
    others = [label_ for label_ in study.labels if label_ != reference]
    if reference not in study.labels or not others:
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
    for maze in study.mazes:
        ref = study.get(maze, reference)
        if ref is None:
            continue
        for label_ in others:
            other = study.get(maze, label_)
            if other is None:
                continue
            tests = compare_cells(ref, other)
            (ka, na), (kb, nb) = ref.goals(), other.goals()
            ra, rb = (100 * ka / na if na else math.nan), (100 * kb / nb if nb else math.nan)
            rows.append(
                [
                    maze,
                    display(label_),
                    f"{num(ra, 1)} vs {num(rb, 1)}",
                    pval(tests["goal"].p),
                    pval(tests["goal_seeds"].p),
                    pval(tests["steps"].p),
                    pval(tests["visited_pct"].p),
                    pval(tests["seconds"].p),
                ]
            )
            if label_ == "ddqn-star" and reference == "ddqna":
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
    if reference == "ddqna" and "ddqn-star" in others:
        n = sum(1 for m in study.mazes if study.get(m, "ddqna") and study.get(m, "ddqn-star"))
        out.append(
            f"DDQNA's test goal rate is above DDQN*'s on {wins} of {n} mazes, significantly (χ², p < {ALPHA}) on {sig}.\n"
        )
    return out


def _reward_tables(study: Study) -> list[str]:
    if "ddqna" not in study.labels or "ddqn-star" not in study.labels:
        return []
    out = [
        "### Tables 9–10-like: average total reward per episode, DDQN* vs DDQNA\n",
        "Mean ± sd over seeds of a run's mean episode return (shaped reward); paper in parentheses.\n",
    ]
    rows = []
    for maze in study.mazes:
        a, b = study.get(maze, "ddqn-star"), study.get(maze, "ddqna")
        if a is None or b is None:
            continue
        row = [maze]
        for cell, algo, src, get in (
            (a, "ddqn-star", paper.TABLE9, lambda r: r.train_mean("reward")),
            (b, "ddqna", paper.TABLE9, lambda r: r.train_mean("reward")),
            (a, "ddqn-star", paper.TABLE10, lambda r: r.test.get("reward_mean")),
            (b, "ddqna", paper.TABLE10, lambda r: r.test.get("reward_mean")),
        ):
            row.append(with_paper(pm(*_cell_value(cell, get), 1), paper.lookup(src, maze, algo)))
        rows.append(row)
    out.append(table(["Maze", "Train DDQN*", "Train DDQNA", "Test DDQN*", "Test DDQNA"], rows) + "\n")
    return out


def _ablation_tables(study: Study) -> list[str]:
    # DDQNA cells by p: a grid value, or the default p = 0.5 of a plain ddqna cell
    by_p: dict[float, str] = {}
    for label_ in study.labels:
        cell = next(c for c in study.cells if c.cell == label_)
        if cell.algo != "ddqna" or set(cell.params) - {"guidance_p"}:
            continue
        p = float(cell.params.get("guidance_p", cell.runs[0].config.get("guidance_p", 0.5)))
        by_p.setdefault(p, label_)
    if len(by_p) < 2:
        return ["*The ablation tables need DDQNA cells with at least two values of p.*\n"]
    ps = sorted(by_p)
    goal = METRIC_ROWS[3][2]
    out = [
        "### Table 2-like: test reached goal (%) per maze and p\n",
        "Mean ± sd over seeds; the paper's single run in parentheses.\n",
    ]
    rows = []
    per_p: dict[float, list[float]] = {p: [] for p in ps}
    for maze in study.mazes:
        row = [maze]
        for p in ps:
            mean, sd = _cell_value(study.get(maze, by_p[p]), goal)
            if _finite(mean):
                per_p[p].append(mean)
            row.append(with_paper(pm(mean, sd, 1), paper.lookup(paper.TABLE2, maze, p)))
        rows.append(row)
    out.append(table(["Maze"] + [f"p = {p:g}" for p in ps], rows) + "\n")
    out.append("### Table 3-like: test goal rate over all mazes\n")
    out.append("Mean and sample sd across mazes of each maze's mean over seeds (paper in parentheses).\n")
    complete = len(study.mazes) == 8 and all(m in paper.TABLE2 for m in study.mazes)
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
    best = max(means, key=lambda p: means[p] if _finite(means[p]) else -1)
    out.append(f"Highest mean test goal rate over mazes: p = {best:g} ({num(means[best], 1)} %).\n")
    if 0.5 in by_p:
        out.append("### p = 0.5 against the other values\n")
        out.append("Chi-square on pooled test goals and Welch's t on per-seed goal rates, per maze.\n")
        rows = []
        for maze in study.mazes:
            ref = study.get(maze, by_p[0.5])
            if ref is None:
                continue
            for p in ps:
                other = study.get(maze, by_p[p])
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
        [maze] + [pm(*_cell_value(study.get(maze, by_p[p]), METRIC_ROWS[3][3]), 1) for p in ps]
        for maze in study.mazes
    ]
    out.append(table(["Maze"] + [f"p = {p:g}" for p in ps], rows) + "\n")
    return out


def _episode_stats(cell: Cell, key: str, digits: int) -> str:
    values = cell.pooled(key)
    mean, sd = mean_sd(values)
    lo, hi = mean_ci(values)
    return f"{pm(mean, sd, digits)} {interval(lo, hi, digits)}"


def _scalability_tables(study: Study) -> list[str]:
    out: list[str] = []
    # the mazes of an obstacle series (env-09-k1, -k2, ...); every maze when there is none
    series = [c for c in study.cells if c.family != c.maze] or list(study.cells)
    algos = list(dict.fromkeys(c.cell for c in series))
    for label in algos:
        cells = [c for c in series if c.cell == label]
        families = list(dict.fromkeys(c.family for c in cells))
        out.append(f"### Table 11-like: {display(label)} across maze sizes and obstacle counts\n")
        out.append(
            "Per-episode test values pooled over seeds: mean ± sd [95 % t interval]; goal: rate % [Wilson 95 %]. "
            "The paper's row (one run, 100 episodes) follows ours.\n"
        )
        rows = []
        for family in families:
            for cell in sorted((c for c in cells if c.family == family), key=lambda c: c.obstacles):
                k, n = cell.goals()
                lo, hi = wilson(k, n)
                size = f"{family} ({cell.runs[0].shape[0]}×{cell.runs[0].shape[1]})"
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
                    paper.TABLE11.get(cell.maze) if label == "ddqna" else None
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
        out.append(f"### Table 12-like: {display(label)}, fewest against most obstacles\n")
        out.append(
            "Mean ± sd of the pooled test episodes (goal: rate ± its binomial standard error, as the paper prints it). "
            "p: Welch's t (the paper used Student's t) for continuous metrics, chi-square for goals.\n"
        )
        rows = []
        for family in families:
            fam = sorted((c for c in cells if c.family == family), key=lambda c: c.obstacles)
            if len(fam) < 2:
                continue
            lo_c, hi_c = fam[0], fam[-1]
            theirs = (
                paper.TABLE12.get(family)
                if (lo_c.obstacles, hi_c.obstacles) == (1, 3) and label == "ddqna"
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
                    family if key == "visited_pct" else "",
                    {"visited": "Visited cells (%)", "steps": "Average steps", "seconds": "Time (s)"}[metric],
                    pm(*mean_sd(a), digits),
                    pm(*mean_sd(b), digits),
                    pval(p),
                ]
                t = theirs[metric] if theirs else None
                row += (
                    [f"{t[0]:.2f} ± {t[1]:.2f}", f"{t[2]:.2f} ± {t[3]:.2f}", f"{t[4]:.4f}"]
                    if t
                    else [DASH] * 3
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
            row += (
                [f"{t[0]:.2f} ± {t[1]:.2f}", f"{t[2]:.2f} ± {t[3]:.2f}", f"{t[4]:.4f}"] if t else [DASH] * 3
            )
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


def _outcomes(cell: Cell) -> tuple[dict[str, int], str]:
    reasons = cell.reasons()
    counts = {
        "Goal": reasons.get("goal", 0),
        "Hit": sum(reasons.get(r, 0) for r in COLLISIONS),
        "Max steps": reasons.get("max_steps", 0),
    }
    text = ", ".join(f"{k} ({v})" for k, v in sorted(counts.items(), key=lambda kv: -kv[1]) if v)
    return counts, text or DASH


def _reward_shaping_tables(study: Study) -> list[str]:
    if "ddqn" not in study.labels or "ddqn-star" not in study.labels:
        return ["*Table 13 needs both DDQN and DDQN* cells.*\n"]
    out = [
        "### Table 13-like: DDQN against DDQN*\n",
        "Per-episode test values pooled over seeds, mean ± sd; p: Welch's t for continuous metrics, chi-square on the "
        "end-reason counts (goal / hit / max steps) for the outcome. Paper values (one run of 100 episodes) on the right; "
        f"bold: p < {ALPHA}.\n",
    ]
    rows = []
    for maze in study.mazes:
        a, b = study.get(maze, "ddqn"), study.get(maze, "ddqn-star")
        if a is None or b is None:
            continue
        theirs = paper.TABLE13.get(maze, {})
        for i, (key, metric, label, digits) in enumerate(
            (
                ("visited_pct", "visited", "Visited cells (%)", 2),
                ("steps", "steps", "Step count", 2),
                ("reward", "reward", "Total reward", 2),
                ("seconds", "seconds", "Time (s)", 4),
            )
        ):
            x, y = a.pooled(key), b.pooled(key)
            t = theirs.get(metric)
            rows.append(
                [
                    maze if i == 0 else "",
                    label,
                    pm(*mean_sd(x), digits),
                    pm(*mean_sd(y), digits),
                    pval(welch_t(x, y).p),
                    f"{t[0]:.2f} ± {t[1]:.2f}" if t else DASH,
                    f"{t[2]:.2f} ± {t[3]:.2f}" if t else DASH,
                    t[4] if t else DASH,
                ]
            )
        ca, ta = _outcomes(a)
        cb, tb = _outcomes(b)
        p = chi_square([list(ca.values()), list(cb.values())]).p
        t = theirs.get("reasons")
        rows.append(["", "End reason", ta, tb, pval(p), *(t if t else (DASH,) * 3)])
    out.append(
        table(
            ["Maze", "Metric", "DDQN", "DDQN*", "p", "paper DDQN", "paper DDQN*", "paper p"],
            rows,
            ["l", "l"] + ["r"] * 6,
        )
        + "\n"
    )
    return out


def _time_section(study_json: dict[str, Any], records: list[RunRecord], extra: dict[str, float]) -> list[str]:
    out = ["## Time: where it went\n"]
    sessions = study_json.get("sessions", [])
    wall = study_json.get("wall_seconds", math.nan)
    line = f"Runner wall time **{duration(wall)}**"
    if len(sessions) > 1:
        line += (
            f" over {len(sessions)} sessions ("
            + ", ".join(
                f"{duration(s.get('wall_seconds', 0))} on {s.get('backend')} × {s.get('workers')}"
                for s in sessions
            )
            + ")"
        )
    elif sessions:
        line += f" on the {sessions[0].get('backend')} backend with {sessions[0].get('workers')} workers"
    batches, sb3 = study_json.get("batches", 0), study_json.get("sb3_jobs", 0)
    line += (
        f"; {batches} stacked DQN batch{'es' if batches != 1 else ''} (≤ {study_json.get('stack', '?')} runs each) "
        f"and {sb3} SB3 job{'s' if sb3 != 1 else ''}."
    )
    out.append(line + "\n")
    if extra:
        out.append("After the runs: " + ", ".join(f"{k} {duration(v)}" for k, v in extra.items()) + ".\n")
    split = study_json.get("per_algo", {})
    if split:
        steps: dict[str, list[float]] = {}
        for r in records:
            s = steps.setdefault(r.algo, [0.0, 0.0])
            s[0] += float(r.train.get("env_steps", 0) or 0)
        rows = []
        for algo, e in split.items():
            rows.append(
                [
                    display(algo),
                    str(e["runs"]),
                    str(e["jobs"]),
                    duration(e["job_seconds"]),
                    f"{100 * e['share']:.1f} %",
                    duration(e["train_seconds"]),
                    duration(e.get("import_seconds", 0.0)),
                    duration(e.get("test_and_files_seconds", 0.0)),
                    f"{steps.get(algo, [0])[0] / e['train_seconds']:.0f}"
                    if e["train_seconds"] > 0 and algo in steps
                    else DASH,
                ]
            )
        out.append(
            "Worker time per algorithm (every job executed, in every session). A stacked batch trains its runs together, so its "
            "training time counts once for all of them; *start-up* is a worker's first imports; *test + files* covers the test "
            "episodes, plots and run files. *Env steps/s* is training env steps of all the algorithm's runs over its training time.\n"
        )
        out.append(
            table(
                [
                    "Algorithm",
                    "Runs",
                    "Jobs",
                    "Worker time",
                    "Share",
                    "Training",
                    "Start-up",
                    "Test + files",
                    "Env steps/s",
                ],
                rows,
            )
            + "\n"
        )
    return out


# ---------------------------------------------------------------------------- report


def build_report(
    *,
    title: str,
    description: str,
    config_path: str,
    tables: list[str],
    records: list[RunRecord],
    cells: list[Cell],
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
    study = Study(cells)
    algos = list(dict.fromkeys(c.cell for c in cells))
    lines = [f"# Study `{title}`\n"]
    if description:
        lines.append(description + "\n")
    lines.append(
        f"Config `{config_path}` · {len(records)} runs: {len(study.mazes)} mazes × {len(algos)} algorithm cells × {seeds} seeds · "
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
    for section in tables if records else []:
        if section == "algorithms":
            lines.append("## Algorithms (paper Tables 6, 7, 9, 10)\n")
            lines += (
                _algorithm_tables(study)
                + _across_mazes(study)
                + _wilson_table(study)
                + _reference_tests(study, "ddqna")
                + _reward_tables(study)
            )
        elif section == "ablation-p":
            lines.append("## The A* probability p (paper Tables 2 and 3)\n")
            lines += _ablation_tables(study)
        elif section == "scalability":
            lines.append("## Maze size and obstacle count (paper Tables 11 and 12)\n")
            lines += _scalability_tables(study)
        elif section == "reward-shaping":
            lines.append("## Reward shaping alone (paper Table 13)\n")
            lines += _reward_shaping_tables(study)
    lines += _time_section(study_json, records, extra_times or {})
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
    """Write report.md atomically."""
    atomic_write_text(path, text)
    return path


# ---------------------------------------------------------------------------- plots


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path: Path) -> None:
    plt = _plt()
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_stream(path, lambda handle: fig.savefig(handle, format="png", dpi=100))
    plt.close(fig)


def _colors(labels: list[str]) -> dict[str, Any]:
    plt = _plt()
    cmap = plt.get_cmap("tab10")
    return {label_: cmap(i % 10) for i, label_ in enumerate(labels)}


def figure_path(plots_dir: Path, prefix: str, name: str, taken: set[Path] | None = None) -> Path:
    """``plots_dir/<prefix>-<name>.png`` with ``name`` (a maze name, a cell label: user data)
    made one safe file name, so a figure is never written outside ``plots_dir``; a name that
    is already ``taken`` (two names that clean to one) gets ``-2``, ``-3``, ..."""
    stem = f"{prefix}-{safe_component(name, 'unnamed')}"
    path = plots_dir / f"{stem}.png"
    n = 1
    while taken is not None and path in taken:
        n += 1
        path = plots_dir / f"{stem}-{n}.png"
    if taken is not None:
        taken.add(path)
    return path


def plot_learning_curves(plots_dir: Path, cells: list[Cell]) -> list[Path]:
    """``learning-<maze>.png`` per maze: training goal rate against episode, mean over seeds
    with a ±1 sd band, one line per cell."""
    plt = _plt()
    labels = list(dict.fromkeys(c.cell for c in cells))
    colors = _colors(labels)
    written = []
    taken: set[Path] = set()
    for maze in dict.fromkeys(c.maze for c in cells):
        fig, ax = plt.subplots(figsize=(8, 4.5))
        for cell in (c for c in cells if c.maze == maze):
            length = min((len(r.history) for r in cell.runs), default=0)
            window = max(1, min(100, length // 10 or 1))
            x, mean, sd = cell.curve(window)
            if not len(x):
                continue
            ax.plot(x, 100 * mean, color=colors[cell.cell], label=f"{display(cell.cell)} (n={cell.seeds})")
            ax.fill_between(
                x,
                100 * np.clip(mean - sd, 0, 1),
                100 * np.clip(mean + sd, 0, 1),
                color=colors[cell.cell],
                alpha=0.2,
                linewidth=0,
            )
        ax.set_title(f"{maze}: training goal rate (moving mean, mean ± sd over seeds)")
        ax.set_xlabel("episode")
        ax.set_ylabel("goal rate (%)")
        ax.set_ylim(-2, 102)
        ax.grid(alpha=0.3)
        ax.legend(loc="upper left", fontsize=8)
        fig.tight_layout()
        path = figure_path(plots_dir, "learning", maze, taken)
        _save(fig, path)
        written.append(path)
    return written


def plot_goal_bars(plots_dir: Path, cells: list[Cell]) -> Path:
    """``goal-rates.png``: train and test goal rate per maze and cell (sd over seeds as error
    bars; the paper's value as a black marker where it has one)."""
    plt = _plt()
    labels = list(dict.fromkeys(c.cell for c in cells))
    mazes = list(dict.fromkeys(c.maze for c in cells))
    by_key = {(c.maze, c.cell): c for c in cells}
    colors = _colors(labels)
    fig, axes = plt.subplots(
        2, 1, figsize=(max(7, 1.2 * len(mazes) * max(1, len(labels)) / 2.5), 7), sharex=True
    )
    width = 0.8 / max(1, len(labels))
    for ax, (phase, getter, table_) in zip(
        axes, (("training", METRIC_ROWS[3][3], paper.TABLE6), ("test", METRIC_ROWS[3][2], paper.TABLE7))
    ):
        for j, label in enumerate(labels):
            xs, means, sds, px, py = [], [], [], [], []
            for i, maze in enumerate(mazes):
                cell = by_key.get((maze, label))
                if cell is None:
                    continue
                mean, sd = _cell_value(cell, getter)
                x = i - 0.4 + width * (j + 0.5)
                xs.append(x)
                means.append(mean)
                sds.append(sd if _finite(sd) else 0.0)
                theirs = paper.lookup(table_, maze, label, "goal") if " " not in label else None
                if theirs is not None:
                    px.append(x)
                    py.append(theirs)
            ax.bar(xs, means, width, yerr=sds, color=colors[label], label=display(label), capsize=2)
            if px:
                ax.scatter(
                    px, py, marker="_", s=120, color="black", zorder=3, label="paper" if j == 0 else None
                )
        ax.set_ylabel(f"{phase} goal rate (%)")
        ax.set_ylim(0, 105)
        ax.grid(axis="y", alpha=0.3)
    axes[0].legend(fontsize=8, ncol=min(6, len(labels) + 1), loc="upper left")
    axes[-1].set_xticks(range(len(mazes)))
    axes[-1].set_xticklabels(mazes, rotation=30, ha="right")
    fig.suptitle("Goal rate per maze and algorithm (mean ± sd over seeds; — paper)")
    fig.tight_layout()
    path = plots_dir / "goal-rates.png"
    _save(fig, path)
    return path


def pick_path_episode(episodes: list[dict[str, Any]]) -> dict[str, Any] | None:
    """The test episode a path figure shows: the first that reached the goal, else the first."""
    for episode in episodes:
        if episode.get("reason") == "goal" and episode.get("path"):
            return episode
    return next((e for e in episodes if e.get("path")), None)


def plot_path_panels(path: Path, title: str, panels: list[dict[str, Any]]) -> Path:
    """A Figures 5–6-like grid of mazes, each with one test path (matplotlib, headless).

    ``panels``: dicts with ``maze`` (``sim.maze.Maze``), ``episode`` (a test episode record
    with ``path`` and ``obstacle_paths``), ``shortest`` (the static A* path) and ``label``.
    Colours as in the paper: start green, goal red, the agent's path purple, the A* shortest
    path red (dashed), walls dark blue, the dynamic obstacles' start yellow.
    """
    plt = _plt()
    from matplotlib.colors import ListedColormap

    n = len(panels)
    cols = min(4, n)
    rows = math.ceil(n / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 3.5 * rows), squeeze=False)
    for ax in axes.flat[n:]:
        ax.axis("off")
    for ax, panel in zip(axes.flat, panels):
        maze = panel["maze"]
        ax.imshow(
            np.asarray(maze.walls, dtype=float), cmap=ListedColormap(["#f4f4f4", "#1f3b73"]), vmin=0, vmax=1
        )
        ax.set_xticks(np.arange(-0.5, maze.cols, 1), minor=True)
        ax.set_yticks(np.arange(-0.5, maze.rows, 1), minor=True)
        ax.grid(which="minor", color="#cccccc", linewidth=0.4)
        ax.tick_params(which="both", length=0, labelbottom=False, labelleft=False)
        shortest = panel.get("shortest") or []
        if shortest:
            ax.plot(
                [c[1] for c in shortest],
                [c[0] for c in shortest],
                color="red",
                linestyle="--",
                linewidth=1.5,
                label="A* shortest",
            )
        episode = panel.get("episode")
        if episode and episode.get("path"):
            trail = episode["path"]
            ax.plot(
                [c[1] for c in trail],
                [c[0] for c in trail],
                color="purple",
                linewidth=2.2,
                alpha=0.85,
                label="agent",
            )
            for obstacle in episode.get("obstacle_paths") or []:
                ax.plot(
                    [c[1] for c in obstacle],
                    [c[0] for c in obstacle],
                    color="goldenrod",
                    linewidth=0.8,
                    alpha=0.6,
                )
        for ob in maze.obstacles:
            ax.scatter(
                [ob.cell[1]],
                [ob.cell[0]],
                marker="s",
                s=60,
                color="gold",
                edgecolors="black",
                linewidths=0.5,
                zorder=3,
            )
        ax.scatter([maze.start[1]], [maze.start[0]], s=80, color="limegreen", edgecolors="black", zorder=4)
        ax.scatter([maze.goal[1]], [maze.goal[0]], s=80, color="red", edgecolors="black", zorder=4)
        ax.set_title(panel.get("label", maze.name), fontsize=9)
    handles, names = axes.flat[0].get_legend_handles_labels()
    if handles:
        fig.legend(handles, names, loc="lower center", ncol=len(handles), fontsize=8)
    fig.suptitle(title)
    fig.tight_layout(rect=(0, 0.04, 1, 0.97))
    _save(fig, path)
    return path


def relative_figures(study_dir: Path, paths: Iterable[Path]) -> list[str]:
    """Figure paths relative to the report, for markdown links."""
    return [os.path.relpath(p, study_dir).replace(os.sep, "/") for p in paths]
