"""The paper's own numbers, transcribed from its text (``paper/000_60b721fcfb012223.txt``),
for the report to print beside ours. Environment ``i`` of the paper is our maze ``env-0i``
(``env-09-k2``: environment 9 with 2 dynamic obstacles). Values are as printed, typos
included (noted where we see one); ``None`` is a dash in the paper.

Metric keys: ``visited`` (visited cells, % of all cells), ``steps`` (average step count),
``seconds`` (calculation time per episode, s), ``goal`` (reached goal, %), ``reward``.
"""

from __future__ import annotations

from typing import Any

ALGOS = ("a2c", "ppo", "ddqn", "ddqn-star", "ddqna")
METRICS = ("visited", "steps", "seconds", "goal")


def env_name(index: int, obstacles: int | None = None) -> str:
    """Paper environment number -> our maze name."""
    return f"env-{index:02d}" + (f"-k{obstacles}" if obstacles is not None else "")


def _by_algo(rows: dict[int, dict[str, tuple]]) -> dict[str, dict[str, dict[str, float]]]:
    """{env: {metric: (a2c, ppo, ddqn, ddqn*, ddqna, imp)}} -> {maze: {algo: {metric: v}}}."""
    out: dict[str, dict[str, dict[str, float]]] = {}
    for env, metrics in rows.items():
        maze = out.setdefault(env_name(env), {})
        for metric, values in metrics.items():
            for algo, value in zip(ALGOS + ("ratio",), values):
                maze.setdefault(algo, {})[metric] = value
    return out


# Table 6: training results over 2000 episodes (last column: DDQNA over DDQN*).
TABLE6 = _by_algo(
    {
        1: {
            "visited": (2.86, 17.01, 13.25, 13.44, 17.56, 1.31),
            "steps": (609.14, 112.97, 333.31, 127.91, 55.29, 2.31),
            "seconds": (1.54, 11.36, 0.70, 8.46, 3.63, 2.33),
            "goal": (0.00, 60.90, 6.60, 4.12, 55.17, 13.39),
        },
        2: {
            "visited": (3.48, 16.27, 14.43, 15.79, 11.90, 0.75),
            "steps": (250.54, 103.08, 167.15, 102.57, 20.66, 4.96),
            "seconds": (0.63, 10.37, 0.35, 6.78, 1.33, 5.10),
            "goal": (0.00, 52.15, 42.60, 35.28, 80.80, 2.29),
        },
        3: {
            "visited": (2.04, 12.77, 10.84, 14.68, 11.14, 0.76),
            "steps": (204.07, 56.09, 236.80, 44.29, 20.84, 2.13),
            "seconds": (0.51, 5.64, 0.51, 2.90, 1.35, 2.15),
            "goal": (0.00, 71.10, 28.50, 70.81, 75.95, 1.07),
        },
        4: {
            "visited": (2.14, 14.15, 14.34, 16.26, 14.96, 0.92),
            "steps": (312.23, 50.85, 173.86, 52.63, 24.77, 2.12),
            "seconds": (0.78, 5.11, 0.37, 3.46, 1.60, 2.16),
            "goal": (0.05, 73.55, 38.20, 57.48, 77.80, 1.35),
        },
        5: {
            "visited": (4.15, 7.57, 11.38, 14.12, 16.80, 1.19),
            "steps": (145.50, 226.53, 234.07, 136.55, 60.27, 2.27),
            "seconds": (0.36, 22.78, 0.49, 9.04, 3.97, 2.28),
            "goal": (0.10, 0.15, 4.05, 2.73, 53.81, 19.71),
        },
        6: {
            "visited": (2.07, 12.25, 10.39, 10.01, 11.33, 1.13),
            "steps": (69.58, 108.23, 229.62, 137.93, 27.50, 5.02),
            "seconds": (0.18, 10.88, 0.48, 9.13, 1.79, 5.10),
            "goal": (0.00, 41.65, 21.10, 9.05, 74.37, 8.22),
        },
        7: {
            "visited": (2.16, 16.84, 11.66, 13.24, 13.50, 1.02),
            "steps": (76.51, 62.84, 207.57, 67.85, 28.40, 2.39),
            "seconds": (0.20, 6.32, 0.44, 4.47, 1.85, 2.42),
            "goal": (0.10, 67.80, 23.70, 48.67, 77.75, 1.60),
        },
        8: {
            "visited": (2.28, 13.85, 13.80, 15.71, 16.65, 1.06),
            "steps": (255.88, 181.32, 220.45, 98.00, 54.24, 1.81),
            "seconds": (0.68, 18.24, 0.46, 6.47, 3.56, 1.82),
            "goal": (0.60, 29.90, 29.55, 34.77, 58.78, 1.69),
        },
    }
)

# Table 7: test results over 100 episodes (its caption repeats Table 6's "2000 episodes").
TABLE7 = _by_algo(
    {
        1: {
            "visited": (4.16, 15.23, 1.0, 3.96, 16.19, 4.09),
            "steps": (115.92, 72.08, 1000.0, 164.03, 19.52, 8.4),
            "seconds": (11.66, 7.25, 3.45, 10.91, 1.3, 8.39),
            "goal": (0, 64.0, 0, 0, 84, None),
        },
        2: {
            "visited": (2.0, 13.42, 2.12, 13.28, 9.55, 0.72),
            "steps": (234.26, 65.13, 65.28, 15.09, 9.61, 1.57),
            "seconds": (23.55, 6.55, 0.02, 1.0, 0.64, 1.56),
            "goal": (0, 76.0, 0, 89, 92, 1.03),
        },
        3: {
            "visited": (2.0, 12.09, 1.22, 16.48, 7.37, 0.45),
            "steps": (179.2, 89.2, 125.95, 49.28, 7.96, 6.19),
            "seconds": (18.02, 8.97, 0.04, 3.28, 0.53, 6.19),
            "goal": (0, 61.0, 0, 81, 83, 1.02),
        },
        4: {
            "visited": (2.0, 12.46, 9.89, 14.98, 13.11, 0.88),
            "steps": (191.06, 36.19, 170.83, 96.82, 13.37, 7.24),
            "seconds": (19.21, 3.64, 0.06, 6.44, 0.89, 7.24),
            "goal": (0, 88.0, 47, 23, 86, 3.74),
        },
        5: {
            "visited": (4.0, 5.13, 2.59, 2.83, 14.37, 5.08),
            "steps": (111.78, 300.41, 446.13, 107.63, 17.16, 6.27),
            "seconds": (11.24, 30.21, 0.15, 7.15, 1.14, 6.27),
            "goal": (0, 0, 0, 0, 87, None),
        },
        6: {
            "visited": (2.0, 12.1, 1.71, 2.31, 10.46, 4.53),
            "steps": (39.48, 37.97, 64.66, 76.58, 11.56, 6.62),
            "seconds": (3.97, 3.82, 0.02, 5.09, 0.77, 6.61),
            "goal": (0, 75.0, 0, 0, 81, None),
        },
        7: {
            "visited": (2.0, 13.65, 5.25, 12.08, 12.05, 1.0),
            "steps": (75.18, 35.06, 140.17, 15.29, 13.59, 1.13),
            "seconds": (7.56, 3.52, 0.05, 1.02, 0.9, 1.13),
            "goal": (0, 68.0, 0, 84, 88, 1.05),
        },
        8: {
            "visited": (2.0, 13.69, 3.82, 17.03, 13.53, 0.79),
            "steps": (194.58, 57.19, 156.23, 301.65, 13.85, 21.78),
            "seconds": (19.57, 5.75, 0.05, 20.06, 0.92, 21.8),
            "goal": (0, 78.0, 1, 70, 82, 1.17),
        },
    }
)

#: Section 4.2: standard deviation over environments 1-8 of the test goal rate (%).
TEST_GOAL_SD_ACROSS_ENVS = {"a2c": 0.0, "ppo": 27.43, "ddqn": 16.84, "ddqn-star": 38.59, "ddqna": 3.39}

# Tables 9 and 10: average total reward, DDQN* vs DDQNA (training over 2000 episodes; test over 100).
TABLE9 = {
    env_name(e): {"ddqn-star": a, "ddqna": b, "improvement_pct": c}
    for e, (a, b, c) in {
        1: (-41564.46, -8287.95, 80.06),
        2: (-27386.35, -744.00, 97.28),
        3: (-8032.47, -1249.97, 84.44),
        4: (-7913.46, -933.82, 88.20),
        5: (-42828.64, -8922.66, 79.17),
        6: (-63962.71, -3208.42, 94.98),
        7: (-18677.85, -2294.12, 87.72),
        8: (-40112.40, -2289.68, 94.29),
    }.items()
}
TABLE10 = {
    env_name(e): {"ddqn-star": a, "ddqna": b, "improvement_pct": c}
    for e, (a, b, c) in {
        1: (-340570.55, -60.60, 99.98),
        2: (-58.65, 40.95, 169.82),
        3: (-478389.00, 21.60, 100.00),
        4: (-46191.90, 9.35, 100.02),
        5: (-252324.95, -83.80, 99.97),
        6: (-238574.50, 4.00, 100.00),
        7: (-495.85, -13.15, 97.35),
        8: (-1131682.05, -8.25, 100.00),
    }.items()
}

# Table 2: test reached goal (%) per environment for DDQNA with p = 0.25, 0.5, 0.75.
ABLATION_P = (0.25, 0.5, 0.75)
TABLE2 = {
    env_name(e): dict(zip(ABLATION_P, v))
    for e, v in {
        1: (82.0, 84.0, 78.0),
        2: (81.0, 92.0, 0.0),
        3: (0.0, 83.0, 76.0),
        4: (90.0, 86.0, 81.0),
        5: (86.0, 87.0, 0.0),
        6: (82.0, 81.0, 100.0),
        7: (79.0, 88.0, 0.0),
        8: (85.0, 82.0, 87.0),
    }.items()
}
# Table 3: mean and sd over environments 1-8 of Table 2 (sd printed with "~").
TABLE3 = {"mean": dict(zip(ABLATION_P, (73.1, 85.3, 52.7))), "sd": dict(zip(ABLATION_P, (29.7, 3.6, 42.6)))}

# Table 11: DDQNA on environments 9-11 with 1-3 obstacles; (mean, sd, ci_low, ci_high) per
# continuous metric, (rate %, wilson_low, wilson_high) for the goal.
_T11 = {
    (9, 1): (
        (7.83, 0.71, 7.69, 7.97),
        (12.18, 1.53, 11.88, 12.48),
        (0.81, 0.10, 0.79, 0.83),
        (96.0, 90.2, 98.4),
    ),
    (9, 2): (
        (7.76, 1.07, 7.54, 7.97),
        (12.18, 2.28, 11.73, 12.63),
        (0.81, 0.15, 0.78, 0.84),
        (90.0, 82.6, 94.5),
    ),
    (9, 3): (
        (5.63, 2.75, 5.08, 6.17),
        (10.27, 18.05, 6.69, 13.85),
        (0.68, 1.20, 0.44, 0.92),
        (52.0, 42.3, 61.5),
    ),
    (10, 1): (
        (6.70, 1.10, 6.48, 6.92),
        (17.62, 6.41, 16.35, 18.89),
        (1.17, 0.43, 1.08, 1.25),
        (94.0, 87.5, 97.2),
    ),
    (10, 2): (
        (6.76, 0.83, 6.59, 6.92),
        (33.08, 117.42, 9.78, 56.38),
        (2.20, 7.81, 0.65, 3.75),
        (90.0, 82.6, 94.5),
    ),
    (10, 3): (
        (7.51, 1.46, 7.23, 7.79),
        (43.88, 19.15, 40.18, 47.58),
        (2.91, 0.74, 2.77, 3.05),
        (83.0, 74.9, 88.9),
    ),
    (11, 1): (
        (6.57, 0.98, 6.39, 6.76),
        (28.67, 9.02, 26.88, 30.46),
        (1.97, 0.59, 1.86, 2.08),
        (91.0, 84.0, 95.2),
    ),
    (11, 2): (
        (7.10, 1.20, 6.88, 7.32),
        (55.96, 20.85, 51.79, 60.12),
        (3.72, 1.21, 3.47, 3.97),
        (87.0, 79.3, 92.4),
    ),
    (11, 3): (
        (8.07, 1.35, 7.82, 8.32),
        (75.46, 22.13, 70.92, 80.01),
        (5.25, 1.48, 4.96, 5.54),
        (82.0, 73.7, 88.6),
    ),
}
TABLE11 = {env_name(e, k): dict(zip(METRICS, values)) for (e, k), values in _T11.items()}

# Table 12: 1 vs 3 obstacles; (mean1, sd1, mean3, sd3, p). Environment 10's visited cells
# with 3 obstacles reads 5.82 ± 2.18 here but 7.51 ± 1.46 in Table 11 (as printed).
_T12 = {
    9: {
        "visited": (7.83, 0.71, 5.63, 2.75, 0.0000),
        "steps": (12.18, 1.53, 10.27, 18.05, 0.2941),
        "seconds": (0.81, 0.10, 0.68, 1.20, 0.2963),
        "goal": (96.00, 1.96, 52.00, 5.00, 0.0000),
    },
    10: {
        "visited": (6.70, 1.10, 5.82, 2.18, 0.0004),
        "steps": (17.62, 6.41, 43.88, 19.15, 0.0000),
        "seconds": (1.17, 0.43, 2.91, 0.74, 0.0000),
        "goal": (94.00, 2.41, 83.00, 3.64, 0.0130),
    },
    11: {
        "visited": (6.57, 0.98, 8.07, 1.35, 0.0000),
        "steps": (28.67, 9.02, 75.46, 22.13, 0.0000),
        "seconds": (1.97, 0.59, 5.25, 1.48, 0.0000),
        "goal": (91.00, 2.89, 82.00, 3.79, 0.0471),
    },
}
TABLE12 = {env_name(e): v for e, v in _T12.items()}

# Table 13: DDQN vs DDQN* on test episodes; (ddqn mean, sd, ddqn* mean, sd, p as printed).
# End reasons are printed as text. Environment 1's DDQN step count reads 10000.00 here but
# 1000.0 in Table 7 (the step limit is 1000).
_T13: dict[int, dict[str, Any]] = {
    1: {
        "visited": (1.00, 0.00, 3.96, 1.89, "< 0.001"),
        "steps": (10000.00, 0.00, 164.03, 298.58, "< 0.001"),
        "reward": (-10000.00, 0.00, -340570.55, 1097449.98, "0.0033"),
        "seconds": (3.45, 0.04, 10.91, 19.87, "< 0.001"),
        "reasons": ("Max steps (100)", "Hit obstacle (100)", "1.000"),
    },
    2: {
        "visited": (2.12, 0.92, 13.28, 2.52, "< 0.001"),
        "steps": (65.28, 100.41, 15.09, 4.99, "< 0.001"),
        "reward": (-164.28, 100.41, -58.65, 312.59, "0.0017"),
        "seconds": (0.02, 0.03, 1.00, 0.33, "< 0.001"),
        "reasons": ("Hit (100)", "Goal (89), Hit (11)", "1.000"),
    },
    3: {
        "visited": (1.22, 0.48, 16.48, 4.64, "< 0.001"),
        "steps": (125.95, 382.31, 49.28, 217.51, "0.083"),
        "reward": (-224.95, 382.31, -478389.00, 4764219.39, "0.318"),
        "seconds": (0.04, 0.13, 3.28, 14.47, "0.028"),
        "reasons": ("Hit (100)", "Goal (81), Hit (19)", "1.000"),
    },
    4: {
        "visited": (9.89, 9.25, 14.98, 9.21, "< 0.001"),
        "steps": (170.83, 447.82, 96.82, 146.57, "0.119"),
        "reward": (-175.83, 487.12, -46191.90, 140763.23, "0.0015"),
        "seconds": (0.06, 0.15, 6.44, 9.75, "< 0.001"),
        "reasons": ("Hit (53), Goal (47)", "Hit (77), Goal (23)", "0.533"),
    },
    5: {
        "visited": (2.59, 0.57, 2.83, 1.78, "0.201"),
        "steps": (446.13, 569.41, 107.63, 258.87, "< 0.001"),
        "reward": (-545.13, 569.41, -252324.95, 911210.05, "0.0068"),
        "seconds": (0.15, 0.19, 7.15, 17.21, "< 0.001"),
        "reasons": ("Hit (100)", "Hit (100)", "1.000"),
    },
    6: {
        "visited": (1.71, 0.46, 2.31, 0.84, "< 0.001"),
        "steps": (64.66, 191.92, 76.58, 237.25, "0.697"),
        "reward": (-163.66, 191.92, -238574.50, 1527199.24, "0.122"),
        "seconds": (0.02, 0.06, 5.09, 15.78, "0.0018"),
        "reasons": ("Hit (100)", "Hit (100)", "1.000"),
    },
    7: {
        "visited": (5.25, 1.44, 12.08, 3.13, "< 0.001"),
        "steps": (140.17, 360.17, 15.29, 7.81, "0.0008"),
        "reward": (-239.17, 360.17, -495.85, 4182.59, "0.542"),
        "seconds": (0.05, 0.12, 1.02, 0.52, "< 0.001"),
        "reasons": ("Hit (100)", "Goal (84), Hit (16)", "1.000"),
    },
    8: {
        "visited": (3.82, 4.96, 17.03, 4.78, "< 0.001"),
        "steps": (156.23, 398.96, 301.65, 219.97, "0.0017"),
        "reward": (-253.23, 399.65, -1131682.05, 1748208.68, "< 0.001"),
        "seconds": (0.05, 0.14, 20.06, 14.63, "< 0.001"),
        "reasons": ("Hit (99), Goal (1)", "Goal (70), Hit (30)", "0.661"),
    },
}
TABLE13 = {env_name(e): v for e, v in _T13.items()}


def lookup(table: dict, *keys: Any) -> Any:
    """``table[k1][k2]...`` or ``None`` when the paper has no such value."""
    node: Any = table
    for key in keys:
        if not isinstance(node, dict) or key not in node:
            return None
        node = node[key]
    return node
