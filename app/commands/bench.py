"""``bench [--only env,guidance,train,study,projection,gui]``: the performance benchmark as one JSON object."""

from __future__ import annotations

import argparse
import json

from app.commands import UserError

#: What ``main.py --help`` says the command does.
HELP = "the performance benchmark, as JSON"


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The ``bench`` command's arguments."""
    p.add_argument("--only", default=None, help="comma-separated: env,guidance,train,study,projection,gui")
    p.add_argument("--quick", action="store_true", help="shorter timings (for tests)")


SECTIONS = ("env", "guidance", "train", "study", "projection", "gui")


def run(args) -> int:
    """Run the chosen benchmark sections and print their figures as JSON."""
    from agents import bench  # numpy and yaml: not loaded while the command line is parsed

    chosen = SECTIONS if not args.only else tuple(s.strip() for s in args.only.split(",") if s.strip())
    unknown = [s for s in chosen if s not in SECTIONS]
    if unknown:
        raise UserError(f"--only: unknown section {unknown[0]!r}; choose from {', '.join(SECTIONS)}")
    quick = args.quick
    out: dict = {}
    for section in chosen:
        if section == "env":
            out["env"] = bench.bench_env(0.5 if quick else 3.0)
        elif section == "guidance":
            out["guidance"] = bench.bench_guidance(0.3 if quick else 2.0)
        elif section == "train":
            out["train"] = bench.bench_train(300 if quick else 3000)
        elif section == "study":
            out["study"] = bench.bench_study(100 if quick else 1500)
        elif section == "projection":  # the committed paper study's work at today's rates
            from agents.study.cost import projection  # scipy: this section only

            out["projection"] = projection(bench.PAPER_STUDY, steps=60 if quick else 300)
        elif section == "gui":
            from app.bench_gui import bench_gui  # pygame: this section only

            out["gui"] = bench_gui(60 if quick else 600)
    out["machine"] = bench.machine()
    print(json.dumps(out, indent=2))
    return 0
