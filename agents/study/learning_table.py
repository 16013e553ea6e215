"""A study's learning table (``learning-table.md``): per maze, test goal rate, mean steps, path ratio and
training wall time of every algorithm in a study folder (its ``results.csv``), beside the A*
planners tested on the same mazes with the same test seeds.

``python -m agents.study.learning_table STUDY_DIR [--out FILE.md]``
"""

from __future__ import annotations

import argparse
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np

from agents.baselines.planners import make_planner
from agents.learning.algorithms import report_order
from agents.runs.evaluate import evaluate
from agents.runs.folder import read_run_yaml
from agents.study.report.markdown import DASH, pm, table
from agents.study.results import read_results
from agents.study.stats import mean_sd
from infra.fileio import atomic_write_text
from sim.maze import Maze

PLANNERS = ("astar-static", "astar-replan")


def _study_cells(study: Path) -> tuple[dict[tuple[str, str], list[dict]], dict[str, Maze]]:
    """Each (maze, cell)'s runs from the study's results.csv, and each maze (from a run's run.yaml)."""
    cells: dict[tuple[str, str], list[dict]] = defaultdict(list)
    mazes: dict[str, Maze] = {}
    for row in read_results(study):
        cells[(row["maze"], row["cell"])].append(
            {
                "seed": row["seed"],
                "episodes": row["test_episodes"],
                "goal_rate": row["test_goal_rate"],
                "steps_mean": row["test_steps_mean"],
                "path_ratio_mean": row["test_path_ratio_mean"],
                "sampled_goal_rate": row.get("sampled_goal_rate"),
                "train_seconds": row["train_wall_seconds"],
            }
        )
        if row["maze"] not in mazes:
            mazes[row["maze"]] = read_run_yaml(study / "runs" / row["run"])[1]
    return cells, mazes


def learning_table(study: Path) -> str:
    """Markdown: one block of rows per maze, one column group per algorithm (mean ± sd over seeds)."""
    cells, mazes = _study_cells(study)
    labels = {k[1] for k in cells}
    algos = report_order(labels)
    for name, maze in mazes.items():  # planners on the same mazes and test seeds
        seeds = sorted({t["seed"] for a in algos for t in cells.get((name, a), [])})
        episodes = next(t["episodes"] for a in algos for t in cells.get((name, a), []))
        for planner in PLANNERS:
            for seed in seeds:
                s = evaluate(
                    make_planner(planner, maze),
                    maze,
                    episodes=episodes,
                    seed=seed,
                    algo=planner,
                    reward="standard",
                    record_paths=False,
                ).summary
                cells[(name, planner)].append({**s, "train_seconds": None})
    columns = algos + list(PLANNERS)
    table_rows: list[list[str]] = []
    means = defaultdict(list)
    for name in sorted(mazes):
        rows = [
            ("goal %", lambda t: 100 * t["goal_rate"], 0),
            ("steps", lambda t: t["steps_mean"], 1),
            ("path ratio", lambda t: t["path_ratio_mean"], 2),
            (
                "goal % sampled",
                lambda t: None if t.get("sampled_goal_rate") is None else 100 * t["sampled_goal_rate"],
                0,
            ),
            ("train s", lambda t: t["train_seconds"], 0),
        ]
        has_sampled = any(t.get("sampled_goal_rate") is not None for c in columns for t in cells[(name, c)])
        rows = [row for row in rows if has_sampled or row[0] != "goal % sampled"]
        for i, (label, get, digits) in enumerate(rows):
            entries = [pm(*mean_sd(get(t) for t in cells[(name, c)]), digits) for c in columns]
            table_rows.append([name if i == 0 else "", label] + entries)
        for c in columns:
            if cells[(name, c)]:
                means[c].append(float(np.mean([t["goal_rate"] for t in cells[(name, c)]])))
    table_rows.append(["**mean**", "goal %"] + [f"**{100 * np.mean(means[c]):.1f}**" for c in columns])
    sampled_means = []
    for c in columns:
        values = [
            t["sampled_goal_rate"]
            for name in mazes
            for t in cells[(name, c)]
            if t.get("sampled_goal_rate") is not None
        ]
        sampled_means.append(f"**{100 * np.mean(values):.1f}**" if values else DASH)
    if any(m != DASH for m in sampled_means):
        table_rows.append(["**mean**", "goal % sampled"] + sampled_means)
    return table(["maze", "metric"] + columns, table_rows, ["l", "l"] + ["r"] * len(columns)) + "\n"


def main(argv: list[str] | None = None) -> int:
    """Print (and optionally write) the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("study")
    parser.add_argument("--out", default=None)
    args = parser.parse_args(argv)
    text = learning_table(Path(args.study))
    print(text)
    if args.out:
        atomic_write_text(args.out, text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
