"""The classroom default on mazes no choice was made on (``README.md`` here, "Held out").

Every rule of the default was chosen on the four painted validation mazes and measured on the 31;
these ten were generated after the last choice, with settings none of those had (12 x 12, three
random walkers, a quarter walls: ``main.py generate``, seeds 9301 to 9310), into ``heldout/mazes/``.
Each target is trained and tested as in ``measure.py`` (``test --seed 0 --episodes 100``), 2 seeds
for a learner; results land in ``heldout/<target>/`` as they are made, and a rerun skips them.

    .venv/bin/python docs/results/classroom-seeing/heldout.py [TARGET ...]

prints each target's mean goal rate, its test episodes at the step limit and the mazes where it is
under ``astar-static``.
"""

from __future__ import annotations

import json
import sys
from statistics import mean

from measure import HERE, main_py, measure_into

FOLDER = HERE / "heldout"
MAZE_FOLDER = FOLDER / "mazes"
MAZE_SEEDS = range(9301, 9311)
SEEDS = (0, 1)
#: target -> (training arguments, or None for a planner / the shipped agent; seeds)
TARGETS: dict[str, tuple[list[str] | None, tuple[int, ...]]] = {
    "astar-static": (None, (0,)),
    "astar-replan": (None, (0,)),
    "seeing-agent": (None, (0,)),
    "classroom": (["--preset", "classroom"], SEEDS),  # the default, as the app trains it
    # the default before mask_risk, for the difference the last choice made
    "classroom-patient": (["--preset", "classroom", "--set", "mask_risk=any"], SEEDS),
    # the mask's corner rule, measured here after it was written ("Held out with patrols, and a diagonal that stays")
    "classroom-corner-stay": (["--preset", "classroom", "--set", "mask_corner_stay=true"], SEEDS),
}


def generate_once(path, *args: str) -> bool:
    """``main.py generate ARGS --out PATH`` unless ``path`` is there (a held-out maze is never
    made again); True when it was made now."""
    if path.exists():
        return False
    path.parent.mkdir(parents=True, exist_ok=True)
    main_py("generate", *args, "--out", str(path))
    return True


def mazes() -> list:
    """The held-out mazes, generated the first time (never overwritten)."""
    for seed in MAZE_SEEDS:
        generate_once(
            MAZE_FOLDER / f"held-{seed}.yaml",
            *("--rows", "12", "--cols", "12", "--dynamic", "3", "--density", "0.25", "--seed", str(seed)),
        )
    return sorted(MAZE_FOLDER.glob("held-*.yaml"))


def summary(found_mazes: list, folder=FOLDER, targets=None) -> None:
    """One line per target measured so far (of ``targets`` in ``folder``; default: this script's)."""
    targets = TARGETS if targets is None else targets
    results = {
        name: {
            m.stem: [
                json.loads(p.read_text())
                for s in seeds
                if (p := folder / name / f"{m.stem}__s{s}.json").exists()
            ]
            for m in found_mazes
        }
        for name, (_, seeds) in targets.items()
    }
    static = {m: 100 * rs[0]["goal_rate"] for m, rs in results["astar-static"].items() if rs}
    for name, found in results.items():
        if not all(found.values()):
            continue
        rate = {m: 100 * mean(r["goal_rate"] for r in rs) for m, rs in found.items()}
        limit = sum(r["end_reasons"].get("max_steps", 0) for rs in found.values() for r in rs)
        under = [m for m, v in rate.items() if m in static and v < static[m]]
        ratios = [r["path_ratio_mean"] for rs in found.values() for r in rs if r.get("path_ratio_mean")]
        ratio = f"{mean(ratios):.2f}" if ratios else "-"
        per = " ".join(f"{m.split('-')[-1]} {v:.0f}" for m, v in rate.items())
        print(
            f"{name:18s} mean {mean(rate.values()):5.1f} %  path ratio {ratio}  step limit {limit}  "
            f"under astar-static: {under or 'none'}  ({per})"
        )


if __name__ == "__main__":
    import torch

    torch.set_num_threads(1)
    held = mazes()
    for target in sys.argv[1:] or list(TARGETS):
        train, seeds = TARGETS[target]
        for seed in seeds:
            for maze in held:
                measure_into(FOLDER, target, train, maze, seed)
    summary(held)
