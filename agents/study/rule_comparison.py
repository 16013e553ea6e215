"""The paper's Table 6 beside ours under both ``blocked_move`` rules: the evidence for the rule.

Training episodes show what a blocked move does far better than test goal rates: if a wall
ended the episode, a wandering agent's training episodes would be a few steps long and visit
a few cells; if it keeps the agent in place they run to tens or hundreds of steps, as the
paper's do. This module reads the "Table 6-like" section of two study reports written by
``agents.study.report`` (one per rule) and prints training goal rate, steps and visited % per
algorithm and maze, with the paper's values, plus how far each rule is from the paper.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

from agents.learning.algorithms import label
from agents.study import paper_numbers as paper
from agents.study.report.markdown import num, table

#: report row label -> the paper's metric key
_METRICS = {"Reached goal (%)": "goal", "Average steps": "steps", "Visited cells (%)": "visited"}
#: the paper's table columns (its algorithms, under their short names) -> algorithm id
_ALGO_COLUMNS = {label(algo): algo for algo in paper.ALGOS}
_NUMBER = re.compile(r"^\s*(-?[\d.]+|nan)")


def read_table6(report_md: str) -> dict[tuple[str, str, str], float]:
    """``{(maze, algo, metric): our mean}`` from a report's "Table 6-like" section."""
    start = report_md.find("### Table 6-like")
    if start < 0:
        raise ValueError("the report has no 'Table 6-like' section")
    lines = report_md[start:].splitlines()
    header: list[str] = []
    out: dict[tuple[str, str, str], float] = {}
    maze = ""
    for line in lines[1:]:
        if line.startswith("### "):
            break
        if not line.startswith("|"):
            continue
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if cells[:2] == ["Maze", "Metric"]:
            header = cells
            continue
        if not header or set(cells[0]) <= {":", "-", " "} and cells[0]:
            continue
        maze = cells[0] or maze
        metric = _METRICS.get(cells[1])
        if metric is None:
            continue
        for name, value in zip(header[2:], cells[2:]):
            algo = _ALGO_COLUMNS.get(name)
            match = _NUMBER.match(value)
            if algo and match:
                out[(maze, algo, metric)] = float(match.group(1))
    return out


def comparison_markdown(stay_report: Path, collide_report: Path) -> str:
    """The Table 6 comparison (paper | stay | collide) as markdown."""
    stay = read_table6(stay_report.read_text(encoding="utf-8"))
    collide = read_table6(collide_report.read_text(encoding="utf-8"))
    mazes = sorted({m for m, _, _ in stay} | {m for m, _, _ in collide})
    algos = [
        a for a in _ALGO_COLUMNS.values() if any(k[1] == a for k in stay) or any(k[1] == a for k in collide)
    ]
    rows = []
    gaps: dict[str, dict[str, list[float]]] = {"stay": {}, "collide": {}}
    for maze in mazes:
        for algo in algos:
            row = [maze, algo]
            for metric, digits in (("goal", 1), ("steps", 1), ("visited", 1)):
                theirs = paper.lookup(paper.TABLE6, maze, algo, metric)
                ours = {
                    rule: found.get((maze, algo, metric))
                    for rule, found in (("stay", stay), ("collide", collide))
                }
                row += [num(theirs, digits), num(ours["stay"], digits), num(ours["collide"], digits)]
                # the gap counts only where the paper and both rules have a value: the same cells for each rule
                if theirs is not None and all(v is not None and math.isfinite(v) for v in ours.values()):
                    for rule, value in ours.items():
                        gaps[rule].setdefault(metric, []).append(abs(value - float(theirs)))
            rows.append(row)
    header = [
        "maze",
        "algo",
        "goal % paper",
        "stay",
        "collide",
        "steps paper",
        "stay",
        "collide",
        "visited % paper",
        "stay",
        "collide",
    ]
    summary = []
    for rule in ("stay", "collide"):
        means = [
            sum(v) / len(v) if v else math.nan
            for v in (gaps[rule].get(m, []) for m in ("goal", "steps", "visited"))
        ]
        summary.append([rule, *(num(m, 1) for m in means), str(len(gaps[rule].get("goal", [])))])
    gap_header = ["rule", "mean abs. gap to the paper: goal %", "steps", "visited %", "cells"]
    return (
        table(header, rows, ["l", "l"] + ["r"] * (len(header) - 2))
        + "\n\n"
        + table(gap_header, summary)
        + "\n"
    )
