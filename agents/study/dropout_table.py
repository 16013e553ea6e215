"""Table 7 three ways from a study folder: greedy, dropout left on, and the paper's numbers.

The table is the report's dropout section (``agents.study.report.dropout``), read here from a
study's ``results.csv``. ``--trained-as DIR`` checks that only the test differs: every training
column of each run equals the same run's in another study folder's ``results.csv`` (timing
columns aside).

``python -m agents.study.dropout_table STUDY_DIR [--trained-as DIR] [--out FILE.md]``
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from agents.study.report.dropout import dropout_section
from agents.study.results import read_results
from infra.fileio import atomic_write_text

#: results.csv training columns that measure time, not what was trained
TIMING_COLUMNS = (
    "train_wall_seconds",
    "train_steps_per_second",
    "train_seconds_mean",
    "train_batched_runs",
    "train_resumed",
)


def three_way(study_dir: Path) -> str:
    """The three-way table of the study in ``study_dir`` as markdown."""
    return "\n".join(dropout_section(read_results(study_dir)))


def training_check(study_dir: Path, other_dir: Path) -> str:
    """One paragraph: the runs both studies hold, and whether every training column is equal."""
    ours = {r["run"]: r for r in read_results(study_dir)}
    theirs = {r["run"]: r for r in read_results(other_dir)}
    shared = sorted(set(ours) & set(theirs))
    differ = []
    for name in shared:
        columns = [c for c in ours[name] if c.startswith("train_") and c not in TIMING_COLUMNS]
        bad = [c for c in columns if ours[name].get(c) != theirs[name].get(c)]
        if bad:
            differ.append(f"{name} ({', '.join(bad)})")
    verdict = (
        "every training column is equal (Table 6 unchanged: only the test differs)"
        if not differ
        else f"{len(differ)} differ: " + "; ".join(differ[:10])
    )
    return f"Training check against `{other_dir}`: {len(shared)} runs in both; {verdict}.\n"


def main(argv: list[str] | None = None) -> int:
    """Print (and optionally write) the three-way table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("study")
    parser.add_argument("--trained-as", default=None, help="another results.csv folder of the same runs")
    parser.add_argument("--out", default=None)
    args = parser.parse_args(argv)
    text = three_way(Path(args.study))
    if args.trained_as:
        text += "\n" + training_check(Path(args.study), Path(args.trained_as))
    print(text, end="")
    if args.out:
        atomic_write_text(args.out, text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
