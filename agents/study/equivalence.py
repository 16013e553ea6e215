"""The equivalence check: do stacked (K = 8) runs learn what runs trained alone learn?

``python -m agents.study.equivalence STACKED_STUDY ALONE_STUDY [--out FILE.md]`` pairs the DQN-family
runs of two study folders by name (``<maze>__<algo>__s<seed>``, from each ``results.csv``) and, for each pair, checks that
each test goal rate lies inside the other's Wilson 95 % interval (``scipy.stats.binomtest``).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from agents.study.report.markdown import interval, table
from agents.study.results import RESULTS_NAME, read_results
from agents.study.stats import wilson
from infra.fileio import atomic_write_text


def _tests(study: Path) -> dict[str, dict]:
    """Each run's test goal rate and episode count, by run name, from the study's results.csv."""
    if not (study / RESULTS_NAME).is_file():
        return {}
    return {
        row["run"]: {"goal_rate": row["test_goal_rate"], "episodes": row["test_episodes"]}
        for row in read_results(study)
    }


def compare(stacked: Path, alone: Path) -> tuple[str, int, int]:
    """A markdown table of the paired runs, and (pairs within each other's interval, pairs)."""
    a, b = _tests(stacked), _tests(alone)
    names = sorted(set(a) & set(b))
    rows = []
    agree = 0
    for name in names:
        ka, na = round(a[name]["goal_rate"] * a[name]["episodes"]), a[name]["episodes"]
        kb, nb = round(b[name]["goal_rate"] * b[name]["episodes"]), b[name]["episodes"]
        ia, ib = wilson(ka, na), wilson(kb, nb)
        ok = ia[0] <= kb / nb <= ia[1] and ib[0] <= ka / na <= ib[1]
        agree += ok
        rows.append(
            [
                name,
                f"{100 * ka / na:.0f} {interval(*ia, 0, 100)}",
                f"{100 * kb / nb:.0f} {interval(*ib, 0, 100)}",
                "yes" if ok else "NO",
            ]
        )
    mean_a = sum(a[n]["goal_rate"] for n in names) / max(len(names), 1)
    mean_b = sum(b[n]["goal_rate"] for n in names) / max(len(names), 1)
    header = ["run", "stacked goal % [Wilson 95 %]", "alone goal % [Wilson 95 %]", "within"]
    lines = [table(header, rows, ["l", "l", "l", "l"]), ""]
    lines.append(
        f"{agree} of {len(names)} pairs within each other's interval; mean goal rate stacked {100 * mean_a:.1f} %, alone {100 * mean_b:.1f} %."
    )
    return "\n".join(lines) + "\n", agree, len(names)


def main(argv: list[str] | None = None) -> int:
    """Print (and optionally write) the comparison table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("stacked")
    parser.add_argument("alone")
    parser.add_argument("--out", default=None)
    args = parser.parse_args(argv)
    table, agree, total = compare(Path(args.stacked), Path(args.alone))
    if total == 0:
        print("no paired runs found (both folders need a results.csv naming the same runs)", file=sys.stderr)
        return 2
    print(table)
    if args.out:
        atomic_write_text(args.out, table)
    return 0


if __name__ == "__main__":
    sys.exit(main())
