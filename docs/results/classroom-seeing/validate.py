"""Choose a rule that lets the classroom agent take a risk on mazes that are not the 31 it is
measured on (``README.md`` here, "Choosing on other mazes").

The four mazes of ``saves/mazes/classroom-validation/`` were painted for this choice, after the
31 measured mazes and unlike any of them: ``snake`` (a one-lane serpentine with a random walker
in it: no route keeps to the move mask, ``mask_routes.py``), ``hall`` (two-lane halls joined by
two-wide gaps, a random walker), ``loop`` (a patrol along the short way round a block) and
``pocket`` (one-lane corridors with one-cell pockets beside them, a random walker). Every
candidate trains on each with ``python main.py train`` on 2 seeds and is tested like the 31
(``measure.py``: ``test --seed 0 --episodes 100``); results land in ``validation/<candidate>/``.

    .venv/bin/python docs/results/classroom-seeing/validate.py [CANDIDATE ...]

prints each candidate's mean goal rate, the mazes where it is under ``astar-static`` and its
test episodes at the step limit.
"""

from __future__ import annotations

import json
import sys
from statistics import mean

from measure import HERE, ROOT, measure_into

MAZES = sorted((ROOT / "saves/mazes/classroom-validation").glob("*.yaml"))
RESULTS = HERE / "validation"
SEEDS = (0, 1)
PATIENT = ["--preset", "classroom", "--set", "obstacle_penalty=0"]  # as measured before the default took them
#: candidate -> (training arguments, or None for a planner; seeds)
CANDIDATES: dict[str, tuple[list[str] | None, tuple[int, ...]]] = {
    "astar-static": (None, (0,)),
    "astar-replan": (None, (0,)),
    # (a), the default before this choice, spelt out as in measure.py
    "seeing-on-200": (
        ["--preset", "seeing", "--init-from", "saves/agents/seeing-10x10", "--episodes", "200"]
        + ["--set", "epsilon_start=0.1", "--set", "learning_rate=0.0001"],
        SEEDS,
    ),
    "patient3": (PATIENT + ["--set", "mask_patience=3"], SEEDS),  # (a''), the default since
    "patient2": (PATIENT + ["--set", "mask_patience=2"], SEEDS),
    "patient5": (PATIENT + ["--set", "mask_patience=5"], SEEDS),
    "patient3-400": (PATIENT + ["--set", "mask_patience=3", "--episodes", "400"], SEEDS),
    # what the mask keeps once it lets go ("Taking the risk better"), on the default's settings
    "risk-reach": (["--preset", "classroom", "--set", "mask_risk=reach"], SEEDS),
    "risk-shortest": (["--preset", "classroom", "--set", "mask_risk=reach-shortest"], SEEDS),
    "risk-fresh": (["--preset", "classroom", "--set", "mask_risk=reach-fresh"], SEEDS),
    # the default (risk-shortest) with the mask judging a diagonal an obstacle blocks at its
    # corner by the cell it leaves the agent on ("Held out with patrols, and a diagonal that stays")
    "corner-stay": (["--preset", "classroom", "--set", "mask_corner_stay=true"], SEEDS),
}


def summary() -> None:
    """One line per candidate measured so far."""
    static = {
        m.stem: json.loads((RESULTS / "astar-static" / f"{m.stem}__s0.json").read_text())["goal_rate"]
        for m in MAZES
        if (RESULTS / "astar-static" / f"{m.stem}__s0.json").exists()
    }
    for name, (_, seeds) in CANDIDATES.items():
        found = {
            m.stem: [
                json.loads(p.read_text())
                for s in seeds
                if (p := RESULTS / name / f"{m.stem}__s{s}.json").exists()
            ]
            for m in MAZES
        }
        if not all(found.values()):
            continue
        rate = {m: 100 * mean(r["goal_rate"] for r in rs) for m, rs in found.items()}
        limit = sum(r["end_reasons"].get("max_steps", 0) for rs in found.values() for r in rs)
        under = [m for m, v in rate.items() if m in static and v < 100 * static[m]]
        per = " ".join(f"{m} {v:.0f}" for m, v in rate.items())
        print(
            f"{name:14s} mean {mean(rate.values()):5.1f} %  ({per})  step limit {limit}  under astar-static: {under or 'none'}"
        )


if __name__ == "__main__":
    import torch

    torch.set_num_threads(1)
    for candidate in sys.argv[1:] or list(CANDIDATES):
        train, seeds = CANDIDATES[candidate]
        for seed in seeds:
            for maze in MAZES:
                measure_into(RESULTS, candidate, train, maze, seed)
    summary()
