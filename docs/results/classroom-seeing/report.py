"""The tables of ``README.md`` here from the result files of ``measure.py`` (``tests/*/*.json``).

    .venv/bin/python docs/results/classroom-seeing/report.py > docs/results/classroom-seeing/tables.md

Writes ``results.csv`` (one row per target, maze and training seed) and prints, in Markdown, the
summary (mean greedy goal rate over the mazes, each maze's seeds averaged first; path ratio;
episodes at the step limit; mazes under ``astar-static``; training time) and the per-maze table.
"""

from __future__ import annotations

import csv
import json
from collections import defaultdict
from pathlib import Path
from statistics import mean

HERE = Path(__file__).resolve().parent
ORDER = ("astar-static", "astar-replan", "seeing-agent")


def load() -> dict[str, dict[str, list[dict]]]:
    """target -> maze -> its result files (one per training seed)."""
    out: dict[str, dict[str, list[dict]]] = defaultdict(lambda: defaultdict(list))
    for path in sorted(HERE.glob("tests/*/*.json")):
        data = json.loads(path.read_text())
        out[path.parent.name][path.stem.rsplit("__", 1)[0]].append(data)
    return out


def write_csv(results) -> None:
    """``results.csv``: the figures of every result file."""
    fields = ["target", "maze", "train_seed", "goal_rate", "path_ratio_mean", "steps_mean"]
    fields += ["dynamic", "max_steps", "train_seconds", "train_episodes"]
    with open(HERE / "results.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=fields, lineterminator="\n")
        writer.writeheader()
        for target, mazes in sorted(results.items()):
            for maze, runs in sorted(mazes.items()):
                for r in runs:
                    writer.writerow(
                        {
                            "target": target,
                            "maze": maze,
                            "train_seed": r.get("train_seed", 0),
                            "goal_rate": r["goal_rate"],
                            "path_ratio_mean": r.get("path_ratio_mean"),
                            "steps_mean": r["steps_mean"],
                            "dynamic": r["end_reasons"]["dynamic"],
                            "max_steps": r["end_reasons"]["max_steps"],
                            "train_seconds": r.get("train_seconds"),
                            "train_episodes": r.get("train_episodes"),
                        }
                    )


def per_maze(runs: list[dict]) -> float:
    """A maze's goal rate (%), its training seeds averaged."""
    return 100 * mean(r["goal_rate"] for r in runs)


def main() -> None:
    """Print the summary and the per-maze table for the mazes every target was measured on."""
    results = load()
    write_csv(results)
    targets = [t for t in ORDER if t in results] + sorted(t for t in results if t not in ORDER)
    static = results.get("astar-static", {})
    for title, keep in (
        ("31 mazes (25 classroom + 6 crossing)", None),
        ("25 classroom mazes", lambda m: m.startswith(("gen-", "painted-"))),
        ("6 crossing mazes", lambda m: not m.startswith(("gen-", "painted-"))),
    ):
        print(f"\n### {title}\n")
        print(
            "| agent | mazes | seeds | goal rate | path ratio | at the step limit | mazes under astar-static | training (s, headless) |"
        )
        print("|---|---|---|---|---|---|---|---|")
        for t in targets:
            mazes = {m: r for m, r in results[t].items() if keep is None or keep(m)}
            if (
                not mazes
                or (keep is not None and len(mazes) < sum(map(keep, static)))
                or (keep is None and len(mazes) < len(static))
            ):
                continue
            rate = mean(per_maze(r) for r in mazes.values())
            ratios = [x["path_ratio_mean"] for r in mazes.values() for x in r if x.get("path_ratio_mean")]
            limit = sum(x["end_reasons"]["max_steps"] for r in mazes.values() for x in r)
            under = [m for m, r in mazes.items() if m in static and per_maze(r) < per_maze(static[m])]
            secs = [x["train_seconds"] for r in mazes.values() for x in r if x.get("train_seconds")]
            seeds = max(len(r) for r in mazes.values())
            print(
                f"| {t} | {len(mazes)} | {seeds} | {rate:.1f} % | {mean(ratios):.2f} | {limit} | "
                f"{len(under)}{' (' + ', '.join(under) + ')' if under else ''} | "
                f"{f'{mean(secs):.0f} (max {max(secs):.0f})' if secs else '–'} |"
            )
    mazes = sorted(static)
    print("\n### Per maze: greedy goal rate (%), training seeds averaged\n")
    print("| maze | " + " | ".join(targets) + " |")
    print("|---|" + "---|" * len(targets))
    for m in mazes:
        cells = [f"{per_maze(results[t][m]):.0f}" if m in results[t] else "" for t in targets]
        print(f"| {m} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
