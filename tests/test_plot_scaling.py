"""One scaling rule for reward curves: the app's live plot and the saved ``plots/learning.png``
both show the bulk of the episodes, not the few early ones of -175 000."""

from __future__ import annotations

import numpy as np

from agents.curves import bulk_limits


def rewards_with_early_loops() -> np.ndarray:
    rng = np.random.default_rng(0)
    bulk = rng.normal(20.0, 15.0, 300)
    bulk[:4] = [-175_000.0, -120_000.0, -90_000.0, -60_000.0]  # an agent looping to the step limit
    return bulk


def history(rewards: np.ndarray) -> list[dict]:
    return [
        {"episode": i, "reward": float(r), "reason": "goal" if r > 0 else "wall", "steps": 10}
        for i, r in enumerate(rewards)
    ]


def test_the_saved_learning_plot_scales_the_reward_axis_to_the_bulk(tmp_path, monkeypatch):
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    from agents.runs.folder import plot_learning

    seen = {}
    savefig = Figure.savefig

    def keep(fig, *args, **kwargs):
        seen["reward_axis"] = fig.axes[1].get_ylim()
        seen["notes"] = [t.get_text() for t in fig.axes[1].texts]
        return savefig(fig, *args, **kwargs)

    monkeypatch.setattr(Figure, "savefig", keep)
    rewards = rewards_with_early_loops()
    out = tmp_path / "plots" / "learning.png"
    out.parent.mkdir()
    plot_learning(out, history(rewards), "a run")
    assert out.stat().st_size > 0
    low, high = seen["reward_axis"]
    lo, hi = bulk_limits(rewards)
    assert low > -1000 and high < 200 and low <= lo and high >= hi  # the bulk, with a margin
    assert seen["notes"] == ["4 episodes beyond the axis (lowest -175,000)"]


def test_the_live_plot_uses_the_same_rule():
    from app.ui.plots import PlotPanel

    rewards = rewards_with_early_loops()
    assert PlotPanel("reward", (0, 0, 255), robust=True).y_limits(rewards) == bulk_limits(rewards)
    few = np.array([-5.0, 3.0, 1.0])
    assert bulk_limits(few) == (-5.0, 3.0)  # too few to tell outliers: the whole range
    assert bulk_limits(np.array([2.0] * 30)) == (2.0, 3.0)
