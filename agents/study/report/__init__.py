"""A study's ``report.md`` in the paper's table layouts, and its figures in ``plots/``.

One module per table family (``algorithms``, ``ablation``, ``scalability``, ``reward_shaping``,
``timing``), registered by name in ``sections.SECTIONS``; the formatting helpers in
``markdown``; what the tables read in ``index``; the figures in ``figures``. This package's
names below are what the ``experiment`` command calls.
"""

from agents.study.report.figures import (
    figure_path,
    pick_path_episode,
    plot_goal_bars,
    plot_learning_curves,
    plot_path_panels,
    relative_figures,
)
from agents.study.report.markdown import display, duration
from agents.study.report.sections import build_report, write_report

__all__ = [
    "build_report",
    "display",
    "duration",
    "figure_path",
    "pick_path_episode",
    "plot_goal_bars",
    "plot_learning_curves",
    "plot_path_panels",
    "relative_figures",
    "write_report",
]
