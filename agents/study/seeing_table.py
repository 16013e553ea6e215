"""The seeing agent's table: ``python -m agents.study.seeing_table DIR [--out FILE.md]``.

``DIR`` holds one folder per agent or planner, each with one ``test.json`` per maze family
(``docs/results/scripts/seeing-agent/measure.sh`` writes them: ``DIR/<agent>/<family>.json``). Agents
named ``<recipe>-s<seed>`` are one recipe over seeds: the table gives its mean ± sd over the
seeds, with each seed's goal rate in brackets."""

from __future__ import annotations

import argparse
import json
import re
import statistics
from pathlib import Path

from infra.fileio import atomic_write_text

#: The families in the order the table shows them (others follow, sorted).
FAMILY_ORDER = ("10x10", "15x15", "20x20", "val-10x10")
PLANNERS = ("astar-static", "astar-replan", "dstar-lite")


def read_results(folder: Path) -> dict[str, dict[str, dict[str, dict]]]:
    """recipe -> family -> seed label -> the test.json summary."""
    out: dict[str, dict[str, dict[str, dict]]] = {}
    for agent in sorted(p for p in folder.iterdir() if p.is_dir()):
        found = re.fullmatch(r"(.+)-s(\d+)", agent.name)
        recipe, seed = (found.group(1), found.group(2)) if found else (agent.name, "")
        for result in sorted(agent.glob("*.json")):
            summary = json.loads(result.read_text(encoding="utf-8"))
            out.setdefault(recipe, {}).setdefault(result.stem, {})[seed] = summary
    return out


def _mean_sd(values: list[float], fmt: str) -> str:
    if not values:
        return "–"
    if len(values) == 1:
        return format(values[0], fmt)
    return f"{format(statistics.mean(values), fmt)} ± {format(statistics.stdev(values), fmt)}"


def cell(runs: dict[str, dict]) -> list[str]:
    """Goal %, path ratio mean, median and the share over 2x for one recipe on one family."""
    seeds = sorted(runs, key=lambda s: int(s) if s else -1)
    goals = [100 * runs[s]["goal_rate"] for s in seeds]
    goal = _mean_sd(goals, ".1f")
    if len(seeds) > 1:
        goal += " (" + ", ".join(f"{g:.1f}" for g in goals) + ")"

    def values(key: str, scale: float = 1.0) -> list[float]:
        return [scale * runs[s][key] for s in seeds if runs[s].get(key) is not None]

    return [
        goal,
        _mean_sd(values("path_ratio_mean"), ".2f"),
        _mean_sd(values("path_ratio_median"), ".2f"),
        _mean_sd(values("path_ratio_over_2", 100.0), ".1f"),
    ]


def table(folder: Path, labels: dict[str, str] | None = None) -> str:
    """The markdown table of every recipe and planner in ``folder``, family by family: the
    recipes named in ``labels`` first, in its order, then the others, then the planners."""
    results = read_results(folder)
    families = sorted(
        {f for r in results.values() for f in r},
        key=lambda f: (FAMILY_ORDER.index(f) if f in FAMILY_ORDER else len(FAMILY_ORDER), f),
    )
    order = list(labels or {})  # labelled recipes in the labels' order, then the rest as found
    agents = sorted(
        (r for r in results if r not in PLANNERS),
        key=lambda r: order.index(r) if r in order else len(order),
    )
    recipes = agents + [p for p in PLANNERS if p in results]
    lines = []
    for family in families:
        first = next(next(iter(r[family].values())) for r in results.values() if family in r)
        lines += [
            f"**{family}** ({first['episodes']} episodes a seed: `{first['maze']}`)",
            "",
            "| agent | seeds | goal % | path ratio mean | median | goal episodes > 2× shortest, % |",
            "|---|---:|---:|---:|---:|---:|",
        ]
        for recipe in recipes:
            runs = results[recipe].get(family)
            if runs:
                name = (labels or {}).get(recipe, recipe)
                lines.append("| " + " | ".join([name, str(len(runs)), *cell(runs)]) + " |")
        lines.append("")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Print (or write) the table."""
    parser = argparse.ArgumentParser(prog="python -m agents.study.seeing_table", description=__doc__)
    parser.add_argument("folder", type=Path)
    parser.add_argument("--out", type=Path, default=None)
    parser.add_argument(
        "--label", action="append", default=[], help="RECIPE=TEXT: what the table calls a recipe"
    )
    args = parser.parse_args(argv)
    if any("=" not in pair for pair in args.label):
        parser.error("--label takes RECIPE=TEXT, e.g. --label cp='the seeing recipe'")
    text = table(args.folder, dict(pair.split("=", 1) for pair in args.label))
    if args.out:
        atomic_write_text(args.out, text)
    else:
        print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
