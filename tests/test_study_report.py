"""The study's statistics (against values computed by hand) and its report's sections on
synthetic cells."""

from __future__ import annotations

import math
import re
from types import SimpleNamespace

import numpy as np
import pytest

from agents.curves import moving_average
from agents.study import results, stats
from agents.study.runner import time_split

from conftest import ROOT

# ---------------------------------------------------------------------------- statistics


def test_welch_against_hand_computation():
    from scipy.stats import t as t_dist

    a, b = [1.0, 2.0, 3.0, 4.0], [2.0, 4.0, 6.0, 8.0, 10.0]
    va, vb = 5 / 3, 10.0  # sample variances
    se2 = va / 4 + vb / 5
    t = (2.5 - 6.0) / math.sqrt(se2)
    df = se2**2 / ((va / 4) ** 2 / 3 + (vb / 5) ** 2 / 4)
    assert t == pytest.approx(-2.25144, abs=1e-5) and df == pytest.approx(5.52079, abs=1e-5)
    res = stats.welch_t(a, b)
    assert res.statistic == pytest.approx(t) and res.dof == pytest.approx(df)
    assert res.p == pytest.approx(2 * t_dist.sf(abs(t), df))
    assert stats.welch_t([3, 3, 3], [3, 3]).p == 1.0
    assert stats.welch_t([3, 3, 3], [4, 4]).p == 0.0
    assert math.isnan(stats.welch_t([1], [1, 2]).p)


def test_chi_square_against_hand_computation():
    from scipy.stats import chi2

    table = np.array([[10, 20, 30], [20, 20, 10]], dtype=float)
    expected = table.sum(1, keepdims=True) * table.sum(0, keepdims=True) / table.sum()
    statistic = ((table - expected) ** 2 / expected).sum()
    res = stats.chi_square(table)
    assert res.statistic == pytest.approx(statistic) and res.dof == 2
    assert res.p == pytest.approx(chi2.sf(statistic, 2))
    # 2x2 with Yates' continuity correction: sum (|O - E| - 0.5)^2 / E
    obs = np.array([[12, 8], [5, 15]], dtype=float)
    exp = obs.sum(1, keepdims=True) * obs.sum(0, keepdims=True) / obs.sum()
    yates = ((np.abs(obs - exp) - 0.5) ** 2 / exp).sum()
    res = stats.goal_chi_square(12, 20, 5, 20)
    assert res.statistic == pytest.approx(yates) and res.p == pytest.approx(chi2.sf(yates, 1))
    # every episode in one outcome in both groups: nothing to test
    assert stats.goal_chi_square(0, 100, 0, 100).p == 1.0
    assert stats.chi_square([[0, 100, 0], [0, 100, 0]]).p == 1.0


def test_wilson_against_hand_computation():
    k, n, z = 8, 10, 1.959963984540054
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    lo, hi = stats.wilson(k, n)
    assert lo == pytest.approx(centre - half, abs=1e-9) and hi == pytest.approx(centre + half, abs=1e-9)
    # the paper's Table 11: 96 of 100 -> [90.2, 98.4]
    lo, hi = stats.wilson(96, 100)
    assert (round(100 * lo, 1), round(100 * hi, 1)) == (90.2, 98.4)
    assert round(100 * stats.proportion_sd(96, 100), 2) == 1.96  # the paper prints 96.00 ± 1.96
    assert all(math.isnan(v) for v in stats.wilson(0, 0))


def test_mean_sd_and_interval():
    from scipy.stats import t as t_dist

    mean, sd = stats.mean_sd([1, 2, 3, 4])
    assert mean == 2.5 and sd == pytest.approx(math.sqrt(5 / 3))
    lo, hi = stats.mean_ci([1, 2, 3, 4])
    half = t_dist.ppf(0.975, 3) * math.sqrt(5 / 3) / 2
    assert (lo, hi) == (pytest.approx(2.5 - half), pytest.approx(2.5 + half))
    assert math.isnan(stats.mean_sd([7])[1]) and stats.mean_sd([7])[0] == 7
    assert np.allclose(moving_average(np.array([1, 0, 1, 1]), 2), [1, 0.5, 0.5, 1])


# ---------------------------------------------------------------------------- the report on synthetic cells


def fake_record(tmp_path, maze, algo, seed, goals, *, params=None, obstacles=1, episodes=20, steps=10.0):
    rng = np.random.default_rng(seed + len(maze) + len(algo))
    eps = []
    for i in range(episodes):
        reason = "goal" if i < goals else ("max_steps" if algo == "ddqn" and i % 2 else "wall")
        eps.append(
            {
                "episode": i + 1,
                "steps": int(steps + rng.integers(0, 5)),
                "reward": float(rng.normal(-50, 10)),
                "reason": reason,
                "visited_pct": float(rng.uniform(2, 10)),
                "seconds": float(rng.uniform(0.001, 0.002)),
            }
        )
    reasons = {
        r: sum(e["reason"] == r for e in eps) for r in ("goal", "wall", "corner", "dynamic", "max_steps")
    }
    test = {
        "algo": algo,
        "maze": maze,
        "episodes": episodes,
        "seed": seed,
        "goal_rate": goals / episodes,
        "end_reasons": reasons,
        "steps_mean": float(np.mean([e["steps"] for e in eps])),
        "steps_sd": 1.0,
        "visited_pct_mean": float(np.mean([e["visited_pct"] for e in eps])),
        "reward_mean": float(np.mean([e["reward"] for e in eps])),
        "seconds_mean": 0.0015,
        "shortest_path_steps": 8,
        "path_ratio_mean": 1.2,
    }
    history = [
        {
            "episode": i,
            "steps": 5,
            "reward": -10.0,
            "reason": "goal" if rng.random() < i / 60 else "wall",
            "visited_pct": 3.0,
            "epsilon": 0.5,
            "loss_mean": 1.0,
            "astar_share": 0.1,
            "seconds": 0.01,
        }
        for i in range(60)
    ]
    params = params or {}
    cell = " ".join([algo] + [f"p={v:g}" for v in params.values()])
    folder = tmp_path / f"{maze}__{cell}__{seed}".replace(" ", "_")
    folder.mkdir(parents=True, exist_ok=True)
    return results.RunRecord(
        name=folder.name,
        path=folder,
        maze=maze,
        series=results.series_of(maze),
        obstacles=obstacles,
        algo=algo,
        cell=cell,
        params=params,
        seed=seed,
        train={"env_steps": 300, "wall_seconds": 1.0},
        test=test,
        history=history,
        episodes=eps,
        config={"guidance_p": params.get("guidance_p", 0.5)},
        shape=(12, 12),
    )


def test_report_sections_on_synthetic_cells(tmp_path):
    from agents.study import report

    records = []
    for maze in ("env-01", "env-02"):
        for algo, goals in (("ddqn", 0), ("ddqn-star", 8), ("ddqna", 16)):
            for seed in range(3):
                records.append(fake_record(tmp_path, maze, algo, seed, goals + seed))
        for p, goals in ((0.25, 10), (0.75, 4)):
            for seed in range(3):
                records.append(fake_record(tmp_path, maze, "ddqna", seed, goals, params={"guidance_p": p}))
    for k in (1, 2, 3):
        for seed in range(3):
            records.append(fake_record(tmp_path, f"env-09-k{k}", "ddqna", seed, 18 - 4 * k, obstacles=k))
    cells = results.build_cells(records)
    study_json = {
        "sessions": [{"backend": "local", "workers": 2, "wall_seconds": 75.0}],
        "wall_seconds": 75.0,
        "batches": 3,
        "sb3_jobs": 0,
        "stack": 8,
        "per_algo": time_split(
            [
                {
                    "algos": ["ddqna"],
                    "runs": ["x"],
                    "written": ["x"],
                    "seconds": 50.0,
                    "train_seconds": 40.0,
                    "import_seconds": 2.0,
                }
            ]
        ),
    }
    text = report.build_report(
        title="synthetic",
        description="d",
        config_path="x.yaml",
        tables=list(("algorithms", "ablation-p", "scalability", "reward-shaping")),
        records=records,
        cells=cells,
        study_json=study_json,
        missing=["env-03__ddqna__s0"],
        figures=[],
        seeds=3,
        episodes=60,
        test_episodes=20,
    )
    assert "**Incomplete:** 1 runs" in text
    assert (
        "Table 2-like" in text and "p = 0.25" in text and "(92)" in text
    )  # Table 2, env-02, p = 0.5 (the plain ddqna cell)
    assert "Table 3-like" in text and "Highest mean test goal rate over mazes: p = 0.5" in text
    assert "Table 11-like" in text and "96.0 [90.2, 98.4]" in text and "env-09 (12×12)" in text
    assert "Table 12-like" in text and "0.2941" in text
    assert "Table 13-like" in text and "Max steps (100)" in text and "Hit obstacle (100)" in text
    assert "Tables 9–10-like" in text and "(-8287.95)" in text
    assert "DDQNA's test goal rate is above DDQN*'s on 2 of 2 mazes" in text
    assert "1 min 15 s" in text
    assert not re.search(r"\bnan\b", text, re.I)
    # the plots draw from the same cells
    paths = report.plot_learning_curves(tmp_path / "plots", cells)
    assert {p.name for p in paths} >= {"learning-env-01.png", "learning-env-09-k3.png"}
    assert report.plot_goal_bars(tmp_path / "plots", cells).stat().st_size > 1000
    from sim.maze import Maze

    maze = Maze.load(ROOT / "saves" / "mazes" / "paper" / "env-01.yaml")
    panel = {
        "maze": maze,
        "episode": {"path": [list(maze.start), list(maze.goal)], "obstacle_paths": []},
        "shortest": [maze.start, maze.goal],
        "label": "x",
    }
    assert (
        report.plot_path_panels(tmp_path / "plots" / "paths.png", "t", [panel, panel]).stat().st_size > 1000
    )


def test_the_report_header_counts_each_cells_seeds():
    """An entry may set its own seeds (``{algo: ddqna, seeds: 5}``): the header says so rather
    than multiplying the common count out to a total that is not the number of runs."""
    from agents.study.report.sections import _seed_counts

    def runs(algo, seeds):  # one cell per maze, as results.build_cells makes them
        return [SimpleNamespace(cell=algo, maze=maze, seeds=seeds) for maze in ("env-01", "env-02")]

    mixed = runs("ddqn", 3) + runs("ppo", 3) + runs("ddqna", 5) + runs("ddqna obs=onehot", 5)
    assert _seed_counts(mixed, ["ddqn", "ppo", "ddqna", "ddqna obs=onehot"], 3) == (
        "3 seeds (5 for ddqna, ddqna obs=onehot)"
    )
    assert _seed_counts(runs("ddqn", 3) + runs("ppo", 3), ["ddqn", "ppo"], 3) == "3 seeds"
    assert _seed_counts(runs("ddqna", 1), ["ddqna"], 3) == "1 seed"
    assert _seed_counts([], ["ddqna"], 3) == "3 seeds"  # nothing finished yet: the config's count
