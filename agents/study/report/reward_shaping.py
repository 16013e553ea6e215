"""The report's ``reward-shaping`` section: the paper's Table 13, DDQN against DDQN*."""

from __future__ import annotations

from agents.learning.algorithms import SHAPING_PAIR
from agents.study import paper_numbers as paper
from agents.study.report.index import CellIndex
from agents.study.report.markdown import ALPHA, DASH, pm, pval, table
from agents.study.results import COLLISIONS, CellResults
from agents.study.stats import chi_square, mean_sd, welch_t

#: the paper's reward ablation: the shaped reward, and the standard one (both without A*)
SHAPED, UNSHAPED = SHAPING_PAIR


def _outcomes(cell: CellResults) -> tuple[dict[str, int], str]:
    reasons = cell.reasons()
    counts = {
        "Goal": reasons.get("goal", 0),
        "Hit": sum(reasons.get(r, 0) for r in COLLISIONS),
        "Max steps": reasons.get("max_steps", 0),
    }
    text = ", ".join(f"{k} ({v})" for k, v in sorted(counts.items(), key=lambda kv: -kv[1]) if v)
    return counts, text or DASH


def reward_shaping_tables(index: CellIndex) -> list[str]:
    """Table 13: DDQN (standard reward) against DDQN* (shaped), per maze and metric."""
    if UNSHAPED not in index.labels or SHAPED not in index.labels:
        return ["*Table 13 needs both DDQN and DDQN* cells.*\n"]
    out = [
        "### Table 13-like: DDQN against DDQN*\n",
        "Per-episode test values pooled over seeds, mean ± sd; p: Welch's t for continuous metrics, chi-square on the "
        "end-reason counts (goal / hit / max steps) for the outcome. Paper values (one run of 100 episodes) on the right; "
        f"bold: p < {ALPHA}.\n",
    ]
    rows = []
    for maze in index.mazes:
        a, b = index.get(maze, UNSHAPED), index.get(maze, SHAPED)
        if a is None or b is None:
            continue
        theirs = paper.TABLE13.get(maze, {})
        for i, (key, metric, label, digits) in enumerate(
            (
                ("visited_pct", "visited", "Visited cells (%)", 2),
                ("steps", "steps", "Step count", 2),
                ("reward", "reward", "Total reward", 2),
                ("seconds", "seconds", "Time (s)", 4),
            )
        ):
            x, y = a.pooled(key), b.pooled(key)
            t = theirs.get(metric)
            rows.append(
                [
                    maze if i == 0 else "",
                    label,
                    pm(*mean_sd(x), digits),
                    pm(*mean_sd(y), digits),
                    pval(welch_t(x, y).p),
                    f"{t[0]:.2f} ± {t[1]:.2f}" if t else DASH,
                    f"{t[2]:.2f} ± {t[3]:.2f}" if t else DASH,
                    t[4] if t else DASH,
                ]
            )
        ca, ta = _outcomes(a)
        cb, tb = _outcomes(b)
        p = chi_square([list(ca.values()), list(cb.values())]).p
        t = theirs.get("reasons")
        rows.append(["", "End reason", ta, tb, pval(p), *(t if t else (DASH,) * 3)])
    out.append(
        table(
            ["Maze", "Metric", "DDQN", "DDQN*", "p", "paper DDQN", "paper DDQN*", "paper p"],
            rows,
            ["l", "l"] + ["r"] * 6,
        )
        + "\n"
    )
    return out
