"""Measure the classroom candidates and their baselines, one process at a time (``README.md`` here).

Every target is tested with ``python main.py test ... --seed 0 --episodes 100``, so all of them
meet the same obstacle draws; a learner is trained first with ``python main.py train`` (its own
test off). Each result lands in ``tests/<target>/<maze>__s<seed>.json`` as soon as it is made (the
test summary, plus the training's wall seconds and its periodic greedy tests), and a target that
is there already is skipped, so the script can be stopped and started again.

    .venv/bin/python docs/results/classroom-seeing/measure.py [TARGET ...]

Run folders go to ``/tmp/classroom-seeing-runs`` (not kept: only the figures are).
"""

from __future__ import annotations

import csv
import io
import json
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[2]
RUNS = Path(tempfile.gettempdir()) / "classroom-seeing-runs"
MAZES = sorted((ROOT / "saves/mazes/classroom").glob("*.yaml")) + sorted(
    (ROOT / "saves/mazes/classroom-crossing").glob("*.yaml")
)
CROSSING = sorted((ROOT / "saves/mazes/classroom-crossing").glob("*.yaml"))
SEEDS = (0, 1, 2)
TEST = ["--seed", "0", "--episodes", "100"]
SEEING = "saves/agents/seeing-10x10"
#: target -> (training arguments or None for a planner / the shipped agent, mazes, seeds)
TARGETS: dict[str, tuple[list[str] | None, list[Path], tuple[int, ...]]] = {
    "astar-static": (None, MAZES, (0,)),
    "astar-replan": (None, MAZES, (0,)),
    "seeing-agent": (None, MAZES, (0,)),
    # (a) the shipped seeing agent trained on the one maze: little exploration, a small step size
    "seeing-on-200": (
        ["--preset", "seeing", "--init-from", SEEING, "--episodes", "200"]
        + ["--set", "epsilon_start=0.1", "--set", "learning_rate=0.0001"],
        MAZES,
        SEEDS,
    ),
    # (a'') (a) with the mask's patience (on its third visit to a cell the agent may move near
    # an obstacle again) and no term for moving towards an obstacle
    "classroom-patient": (
        ["--preset", "classroom", "--set", "mask_patience=3", "--set", "obstacle_penalty=0"],
        MAZES,
        SEEDS,
    ),
    # (a'') with mask_risk=reach-shortest, chosen on the validation mazes ("Taking the risk
    # better"): the mask never lets a move onto an obstacle through, and out of patience keeps
    # only the moves along a static shortest path
    "classroom-risk-shortest": (
        ["--preset", "classroom", "--set", "mask_risk=reach-shortest"],
        MAZES,
        SEEDS,
    ),
    # the default with the mask judging a diagonal that an obstacle blocks at its corner by the
    # cell it leaves the agent on, the zigzag seed's failure ("Held out with patrols, and a diagonal that stays")
    "classroom-corner-stay": (
        ["--preset", "classroom", "--set", "mask_corner_stay=true"],
        MAZES,
        SEEDS,
    ),
    # (a''') patience after 10 visits, with the paper's -20 for moving towards an obstacle
    "classroom-patient10": (["--preset", "classroom", "--set", "mask_patience=10"], MAZES, (0,)),
    # (b) the seeing recipe from scratch on the one maze, with a budget near a class's 3 minutes
    "seeing-scratch-400": (
        ["--preset", "seeing", "--episodes", "400"],
        [m for m in CROSSING if m.stem in ("comb", "zigzag", "door")],
        (0,),
    ),
    # the old classroom default (one-hot cell + move mask), 2000 episodes
    "onehot-mask-2000": (["--set", "obs=onehot", "--set", "action_mask=true"], CROSSING, (0,)),
}


def main_py(*args: str) -> None:
    """``python main.py ARGS``, in this process (a Python and torch start costs some seconds on
    a busy machine, more than a planner's test); a failure stops the script."""
    import contextlib
    import os

    os.chdir(ROOT)
    if str(ROOT) not in sys.path:
        sys.path.insert(0, str(ROOT))
    import main as entry
    from app.commands import dispatch

    with contextlib.redirect_stdout(io.StringIO()):
        code = dispatch(entry.build_parser().parse_args(list(args)))
    if code:
        raise SystemExit(f"main.py {' '.join(args)}: exit code {code}")


def measure(target: str, maze: Path, seed: int) -> None:
    """Train (a learner) and test ``target`` on ``maze``; write its result file."""
    measure_into(HERE / "tests", target, TARGETS[target][0], maze, seed)


def measure_into(results: Path, target: str, train: list[str] | None, maze: Path, seed: int) -> None:
    """Train with ``train`` (``None``: ``target`` is a planner or the shipped agent) and test on
    ``maze``; write ``results/<target>/<maze>__s<seed>.json`` unless it is there already."""
    out = results / target / f"{maze.stem}__s{seed}.json"
    if out.exists():
        return
    run = RUNS / target / f"{maze.stem}__s{seed}"
    extra: dict = {}
    if train is None:
        main_py("test", target, "--maze", str(maze), *TEST, "--out", str(run))
    else:
        if not (run / "train.json").exists():
            if run.exists():
                import shutil

                shutil.rmtree(run)
            main_py(
                "train",
                str(maze),
                *train,
                "--seed",
                str(seed),
                "--test-episodes",
                "0",
                "--out",
                str(run),
                "--quiet",
            )
        main_py("test", str(run), *TEST)
        stats = json.loads((run / "train.json").read_text())
        extra = {
            "train_seconds": stats["wall_seconds"],
            "train_episodes": stats["episodes"],
            "env_steps": stats["env_steps"],
            "eval": list(csv.DictReader(io.StringIO((run / "eval.csv").read_text()))),
        }
    summary = json.loads((run / "test.json").read_text())
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps({**summary, "target": target, "train_seed": seed, **extra}, indent=1))
    print(f"{target} {maze.stem} s{seed}: {100 * summary['goal_rate']:.0f} %", flush=True)


def main(targets: list[str]) -> None:
    """Every (target, seed, maze) in turn, seed by seed so a stopped run still covers every maze."""
    for target in targets or list(TARGETS):
        _, mazes, seeds = TARGETS[target]
        for seed in seeds:
            for maze in mazes:
                measure(target, maze, seed)


if __name__ == "__main__":
    import torch

    torch.set_num_threads(1)
    main(sys.argv[1:])
