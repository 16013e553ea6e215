"""What a study costs and where the time goes: the cost table of ``docs/results/paper-cost.md``.

Three measurements, each on this machine:

- **the work**, from a finished study folder: per cell (algorithm x maze) the env steps and
  gradient updates of its runs (``results.csv``) and the CPU seconds of its jobs
  (``study.json``; a stacked job's seconds are shared among its runs by their env steps);
- **the phases** of one stacked DQN-family step, from a short instrumented training: env step,
  action choice, forward passes, backward pass, optimizer, replay, dropout masks, the rest;
- **the arithmetic limit**: the FLOPs of one Double DQN update (online forward and backward
  plus the two next-state forwards) divided by the FLOP rate a plain ``torch.bmm`` of the same
  shapes reaches here, as run-updates per second per core.

``python -m agents.study.cost STUDY_DIR`` prints the table as markdown.
"""

from __future__ import annotations

import contextlib
import json
import sys
import time
from collections import defaultdict
from pathlib import Path
from typing import Any, Iterator

from agents import bench
from agents.learning.algorithms import is_dqn
from agents.learning.config import AgentConfig
from agents.study.config import load_study
from agents.study.report.markdown import table
from agents.study.results import read_results
from agents.threads import use_threads

PHASES = ("env step", "action choice", "forward", "backward", "optimizer", "replay", "dropout masks", "rest")


def layer_shapes(obs_dim: int, hidden: int, n_actions: int = 8) -> list[tuple[int, int]]:
    """(fan_in, fan_out) of the Q network's four layers."""
    return [(obs_dim, hidden), (hidden, hidden), (hidden, hidden), (hidden, n_actions)]


def flops_per_update(obs_dim: int, hidden: int, batch: int) -> float:
    """FLOPs of one run's Double DQN update: a forward is 2 B sum(in x out); the backward about
    twice a forward; plus the online and target forwards of the next states: five forwards."""
    forward = 2.0 * batch * sum(i * o for i, o in layer_shapes(obs_dim, hidden))
    return 5.0 * forward


def bmm_flop_rate(obs_dim: int, hidden: int, batch: int, k: int, seconds: float = 0.5) -> float:
    """FLOP/s of plain ``torch.bmm`` calls of the network's layer shapes for K runs, one thread."""
    import torch

    operands = [(torch.rand(k, batch, i), torch.rand(k, i, o)) for i, o in layer_shapes(obs_dim, hidden)]
    flops_per_round = sum(2.0 * k * batch * i * o for i, o in layer_shapes(obs_dim, hidden))
    for x, w in operands:  # warm-up
        torch.bmm(x, w)
    rounds, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        for x, w in operands:
            torch.bmm(x, w)
        rounds += 1
    return rounds * flops_per_round / (time.perf_counter() - start)


def arithmetic_limit(obs_dim: int = 2, hidden: int = 64, batch: int = 32, k: int = 8) -> dict[str, float]:
    """Run-updates per second per core that the arithmetic alone would allow."""
    flops = flops_per_update(obs_dim, hidden, batch)
    rate = bmm_flop_rate(obs_dim, hidden, batch, k)
    return {"flops_per_update": flops, "bmm_flops_per_second": rate, "run_updates_per_second": rate / flops}


@contextlib.contextmanager
def _timing(obj: Any, name: str, phase: str, totals: dict[str, float]) -> Iterator[None]:
    """Time every call of ``obj.name`` into ``totals[phase]`` while the block runs."""
    original = getattr(obj, name)

    def timed(*args, **kwargs):
        start = time.perf_counter()
        try:
            return original(*args, **kwargs)
        finally:
            totals[phase] += time.perf_counter() - start

    setattr(obj, name, timed)
    try:
        yield
    finally:
        setattr(obj, name, original)


def phase_profile(
    algo: str, k: int = 8, steps: int = 600, warm: int = 200, **settings: Any
) -> dict[str, Any]:
    """Shares of one stacked step's time by phase, for K runs of ``algo`` on the paper's mazes
    1-8 (run k on maze k mod 8, seed k), after ``warm`` steps."""
    import torch

    # torch: only the measurements load it (the cost table of a finished study needs none)
    from agents.learning import ddqn as ddqn_module
    from agents.learning.trainer import Trainer

    mazes = [bench.paper_maze(f"env-0{i}") for i in range(1, 9)]
    config = AgentConfig.for_algo(algo, episodes=1_000_000, **settings)
    trainer = Trainer([mazes[i % 8] for i in range(k)], [config] * k, list(range(k)))
    for _ in range(warm):
        trainer.step()
    totals: dict[str, float] = defaultdict(float)
    with contextlib.ExitStack() as stack:
        for run in trainer.runs:
            stack.enter_context(_timing(run.env, "step", "env step", totals))
        stack.enter_context(_timing(trainer, "_choose", "action choice", totals))
        stack.enter_context(_timing(trainer.learner, "q_values", "forward", totals))
        stack.enter_context(_timing(trainer.replay, "add", "replay", totals))
        stack.enter_context(_timing(trainer.replay, "sample", "replay", totals))
        stack.enter_context(_timing(ddqn_module, "q_forward", "forward", totals))
        stack.enter_context(_timing(ddqn_module, "dropout_masks", "dropout masks", totals))
        stack.enter_context(_timing(torch.autograd, "grad", "backward", totals))
        stack.enter_context(_timing(trainer.learner, "_adam_step", "optimizer", totals))
        start = time.perf_counter()
        for _ in range(steps):
            trainer.step()
        wall = time.perf_counter() - start
    totals["rest"] = max(0.0, wall - sum(totals.values()))
    return {
        "algo": algo,
        "k": k,
        "steps": steps,
        "run_steps_per_second": steps * k / wall,
        "shares": {phase: totals[phase] / wall for phase in PHASES},
    }


def cell_costs(study_dir: Path) -> list[dict[str, Any]]:
    """Per (cell, maze): runs, env steps, updates and CPU seconds, from a finished study folder."""
    rows = read_results(study_dir)
    study = json.loads((study_dir / "study.json").read_text())
    steps_of = {row["run"]: int(row["train_env_steps"]) for row in rows}
    cpu_of: dict[str, float] = defaultdict(float)
    for job in study.get("jobs", []):
        names = [name for name in job["runs"] if name in steps_of]
        total = sum(steps_of[name] for name in names) or 1
        for name in names:  # a stacked job's seconds, shared by env steps
            cpu_of[name] += job["seconds"] * steps_of[name] / total
    cells: dict[tuple[str, str], dict[str, Any]] = {}
    for row in rows:
        key = (row["cell"], row["maze"])
        cell = cells.setdefault(
            key,
            {"cell": row["cell"], "maze": row["maze"], "runs": 0, "env_steps": 0, "updates": 0, "cpu": 0.0},
        )
        cell["runs"] += 1
        cell["env_steps"] += int(row["train_env_steps"])
        cell["updates"] += int(float(row["train_updates"] or 0))
        cell["cpu"] += cpu_of.get(row["run"], 0.0)
    return list(cells.values())


def cost_report(study_dir: Path, profiles: list[dict[str, Any]], limit: dict[str, float]) -> str:
    """The cost table (per cell and maze, then per cell), the phase shares and the limit, as markdown."""
    cells = cell_costs(study_dir)
    study = json.loads((study_dir / "study.json").read_text())
    lines = [f"# What `{study.get('config')}` costs on this machine", ""]
    lines.append(
        f"Study wall time {study.get('wall_seconds', 0):.0f} s over {study.get('sessions', [{}])[-1].get('workers', '?')} "
        f"workers; {study.get('runs_finished')} of {study.get('runs_total')} runs."
    )
    lines += ["", "## Per cell and maze (sums over seeds)", ""]
    body = [
        [
            c["cell"],
            c["maze"],
            c["runs"],
            c["env_steps"],
            c["updates"],
            f"{c['cpu']:.0f}",
            f"{c['env_steps'] / c['cpu']:.0f}" if c["cpu"] else "-",
        ]
        for c in cells
    ]
    lines.append(
        table(
            ["cell", "maze", "runs", "env steps", "updates", "CPU s", "run-steps / CPU s"],
            [[str(x) for x in r] for r in body],
        )
    )
    per_cell: dict[str, dict[str, float]] = defaultdict(lambda: defaultdict(float))
    for c in cells:
        for key in ("runs", "env_steps", "updates", "cpu"):
            per_cell[c["cell"]][key] += c[key]
    lines += ["", "## Per cell", ""]
    total_cpu = sum(v["cpu"] for v in per_cell.values()) or 1.0
    body = [
        [
            cell,
            int(v["runs"]),
            int(v["env_steps"]),
            int(v["updates"]),
            f"{v['cpu']:.0f}",
            f"{100 * v['cpu'] / total_cpu:.0f} %",
            f"{v['env_steps'] / v['cpu']:.0f}" if v["cpu"] else "-",
        ]
        for cell, v in per_cell.items()
    ]
    lines.append(
        table(
            ["cell", "runs", "env steps", "updates", "CPU s", "share", "run-steps / CPU s"],
            [[str(x) for x in r] for r in body],
        )
    )
    lines += ["", "## Where a stacked step's time goes (instrumented training, paper mazes 1-8)", ""]
    body = [
        [
            p["algo"],
            p["k"],
            f"{p['run_steps_per_second']:.0f}",
            f"{100 * p['run_steps_per_second'] / limit['run_updates_per_second']:.0f} %",
        ]
        + [f"{100 * p['shares'][phase]:.0f} %" for phase in PHASES]
        for p in profiles
    ]
    lines.append(
        table(["algo", "K", "run-updates / s", "of the limit", *PHASES], [[str(x) for x in r] for r in body])
    )
    lines += [
        "",
        f"Arithmetic limit: one update is {limit['flops_per_update'] / 1e6:.2f} MFLOP; plain `torch.bmm` of the "
        f"network's shapes reaches {limit['bmm_flops_per_second'] / 1e9:.1f} GFLOP/s on one core here, so the "
        f"arithmetic allows {limit['run_updates_per_second']:.0f} run-updates/s per core.",
    ]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    """``python -m agents.study.cost STUDY_DIR``: print the cost table as markdown."""
    use_threads(1)
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 1:
        print("usage: python -m agents.study.cost STUDY_DIR", file=sys.stderr)
        return 2
    profiles = [phase_profile(algo, k=k) for algo in ("ddqn", "ddqna") for k in (1, 8, 24)]
    print(cost_report(Path(args[0]), profiles, arithmetic_limit(k=8)), end="")
    return 0


if __name__ == "__main__":
    sys.exit(main())


def _cell_rate(algo: str, params: dict[str, Any], steps: int) -> float:
    """Run-steps per second of one cell: a K = 8 stack on mazes 1-8 (DQN family), or one
    vectorised SB3 training on env-01, after a warm-up."""
    if is_dqn(algo):
        return phase_profile(algo, k=8, steps=steps, warm=100, **params)["run_steps_per_second"]
    from agents.baselines.sb3 import make_model, make_vec_env  # stable-baselines3: the SB3 cells only

    model = make_model(algo, make_vec_env(bench.paper_maze("env-01"), 8), seed=0)
    model.learn(total_timesteps=512)
    start = time.perf_counter()
    model.learn(total_timesteps=steps * 8, reset_num_timesteps=False)
    return (model.num_timesteps - 512) / (time.perf_counter() - start)


def projection(study_dir: Path, workers: int = 2, steps: int = 300) -> dict[str, Any]:
    """Projected time of a study like the one in ``study_dir`` on this machine: each cell's env
    steps there, divided by its rate measured now, summed and spread over ``workers`` cores,
    beside the wall time that study took."""
    if not (study_dir / "study.json").is_file() or not (study_dir / "results.csv").is_file():
        return {"error": f"no finished study in {study_dir} (study.json and results.csv) to project"}
    study = json.loads((study_dir / "study.json").read_text())
    config = load_study(study["config"]) if Path(study["config"]).exists() else None
    cells = cell_costs(study_dir)
    steps_of: dict[str, int] = defaultdict(int)
    for c in cells:
        steps_of[c["cell"]] += c["env_steps"]
    rates, seconds = {}, {}
    for cell, total in steps_of.items():
        algo, *tags = cell.split(" ")
        params = {}
        for tag in tags:
            key, value = tag.split("=", 1)
            params[{"p": "guidance_p"}.get(key, key)] = {"true": True, "false": False}.get(value, value)
        if "guidance_p" in params:
            params["guidance_p"] = float(params["guidance_p"])
        rates[cell] = _cell_rate(algo, params, steps)
        seconds[cell] = total / rates[cell]
    cpu = sum(seconds.values())
    return {
        "study": study.get("config"),
        "config_found": config is not None,
        "cell_run_steps_per_second": rates,
        "cell_cpu_seconds": seconds,
        "projected_wall_seconds": cpu / workers,
        "measured_wall_seconds": study.get("wall_seconds"),
        "workers": workers,
    }
