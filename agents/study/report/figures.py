"""The study's figures in ``plots/``, headless (matplotlib's Agg backend).

``learning-<maze>.png`` (training goal rate against episode, mean over seeds with a ±1 sd band,
per cell), ``goal-rates.png`` (train and test goal rate bars per maze and cell, sd over seeds
as error bars, the paper's value as a marker) and the path panels of the paper's Figures 5–6
(``plot_path_panels``; the ``experiment`` command draws them with the app's renderer).
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any, Iterable

import numpy as np

from agents.study import paper_numbers as paper
from agents.study.report.index import GOAL, cell_value
from agents.study.report.markdown import display, finite
from agents.study.results import CellResults
from infra.fileio import atomic_write_stream
from infra.names import label as shown_name
from infra.names import safe_component


def pyplot():
    """matplotlib's pyplot on the headless Agg backend."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig, path: Path) -> None:
    """Write ``fig`` to ``path`` as a PNG, atomically, and close it."""
    plt = pyplot()
    atomic_write_stream(path, lambda handle: fig.savefig(handle, format="png", dpi=100))
    plt.close(fig)


def _colors(labels: list[str]) -> dict[str, Any]:
    plt = pyplot()
    cmap = plt.get_cmap("tab10")
    return {label: cmap(i % 10) for i, label in enumerate(labels)}


def figure_path(plots_dir: Path, prefix: str, name: str, taken: set[Path] | None = None) -> Path:
    """``plots_dir/<prefix>-<name>.png`` with ``name`` (a maze name, a cell label: user data)
    made one safe file name, so a figure is never written outside ``plots_dir``; a name that
    is already ``taken`` (two names that clean to one) gets ``-2``, ``-3``, ..."""
    stem = f"{prefix}-{safe_component(name, 'unnamed')}"
    path = plots_dir / f"{stem}.png"
    n = 1
    while taken is not None and path in taken:
        n += 1
        path = plots_dir / f"{stem}-{n}.png"
    if taken is not None:
        taken.add(path)
    return path


def plot_learning_curves(plots_dir: Path, cells: list[CellResults]) -> list[Path]:
    """``learning-<maze>.png`` per maze: training goal rate against episode, mean over seeds
    with a ±1 sd band, one line per cell."""
    plt = pyplot()
    labels = list(dict.fromkeys(c.cell for c in cells))
    colors = _colors(labels)
    written = []
    taken: set[Path] = set()
    for maze in dict.fromkeys(c.maze for c in cells):
        fig, ax = plt.subplots(figsize=(8, 4.5))
        for cell in (c for c in cells if c.maze == maze):
            length = min((len(r.history) for r in cell.runs), default=0)
            window = max(1, min(100, length // 10 or 1))
            x, mean, sd = cell.curve(window)
            if not len(x):
                continue
            ax.plot(x, 100 * mean, color=colors[cell.cell], label=f"{display(cell.cell)} (n={cell.seeds})")
            ax.fill_between(
                x,
                100 * np.clip(mean - sd, 0, 1),
                100 * np.clip(mean + sd, 0, 1),
                color=colors[cell.cell],
                alpha=0.2,
                linewidth=0,
            )
        ax.set_title(f"{shown_name(maze)}: training goal rate (moving mean, mean ± sd over seeds)")
        ax.set_xlabel("episode")
        ax.set_ylabel("goal rate (%)")
        ax.set_ylim(-2, 102)
        ax.grid(alpha=0.3)
        ax.legend(loc="upper left", fontsize=8)
        fig.tight_layout()
        path = figure_path(plots_dir, "learning", maze, taken)
        save_figure(fig, path)
        written.append(path)
    return written


def plot_goal_bars(plots_dir: Path, cells: list[CellResults]) -> Path:
    """``goal-rates.png``: train and test goal rate per maze and cell (sd over seeds as error
    bars; the paper's value as a black marker where it has one)."""
    plt = pyplot()
    labels = list(dict.fromkeys(c.cell for c in cells))
    mazes = list(dict.fromkeys(c.maze for c in cells))
    by_key = {(c.maze, c.cell): c for c in cells}
    colors = _colors(labels)
    fig, axes = plt.subplots(
        2, 1, figsize=(max(7, 1.2 * len(mazes) * max(1, len(labels)) / 2.5), 7), sharex=True
    )
    width = 0.8 / max(1, len(labels))
    for ax, (phase, getter, table_) in zip(
        axes, (("training", GOAL.train, paper.TABLE6), ("test", GOAL.test, paper.TABLE7))
    ):
        for j, label in enumerate(labels):
            xs, means, sds, px, py = [], [], [], [], []
            for i, maze in enumerate(mazes):
                cell = by_key.get((maze, label))
                if cell is None:
                    continue
                mean, sd = cell_value(cell, getter)
                x = i - 0.4 + width * (j + 0.5)
                xs.append(x)
                means.append(mean)
                sds.append(sd if finite(sd) else 0.0)
                theirs = paper.lookup(table_, maze, label, "goal") if " " not in label else None
                if theirs is not None:
                    px.append(x)
                    py.append(theirs)
            ax.bar(xs, means, width, yerr=sds, color=colors[label], label=display(label), capsize=2)
            if px:
                ax.scatter(
                    px, py, marker="_", s=120, color="black", zorder=3, label="paper" if j == 0 else None
                )
        ax.set_ylabel(f"{phase} goal rate (%)")
        ax.set_ylim(0, 105)
        ax.grid(axis="y", alpha=0.3)
    axes[0].legend(fontsize=8, ncol=min(6, len(labels) + 1), loc="upper left")
    axes[-1].set_xticks(range(len(mazes)))
    axes[-1].set_xticklabels([shown_name(m) for m in mazes], rotation=30, ha="right")
    fig.suptitle("Goal rate per maze and algorithm (mean ± sd over seeds; — paper)")
    fig.tight_layout()
    path = plots_dir / "goal-rates.png"
    save_figure(fig, path)
    return path


def pick_path_episode(episodes: list[dict[str, Any]]) -> dict[str, Any] | None:
    """The test episode a path figure shows: the first that reached the goal, else the first."""
    for episode in episodes:
        if episode.get("reason") == "goal" and episode.get("path"):
            return episode
    return next((e for e in episodes if e.get("path")), None)


def plot_path_panels(path: Path, title: str, panels: list[dict[str, Any]]) -> Path:
    """A Figures 5–6-like grid of mazes, each with one test path (matplotlib, headless).

    ``panels``: dicts with ``maze`` (``sim.maze.Maze``), ``episode`` (a test episode record
    with ``path`` and ``obstacle_paths``), ``shortest`` (the static A* path) and ``label``.
    Colours as in the paper: start green, goal red, the agent's path purple, the A* shortest
    path red (dashed), walls dark blue, the dynamic obstacles' start yellow.
    """
    plt = pyplot()
    from matplotlib.colors import ListedColormap

    n = len(panels)
    cols = min(4, n)
    rows = math.ceil(n / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 3.5 * rows), squeeze=False)
    for ax in axes.flat[n:]:
        ax.axis("off")
    for ax, panel in zip(axes.flat, panels):
        maze = panel["maze"]
        ax.imshow(
            np.asarray(maze.walls, dtype=float), cmap=ListedColormap(["#f4f4f4", "#1f3b73"]), vmin=0, vmax=1
        )
        ax.set_xticks(np.arange(-0.5, maze.cols, 1), minor=True)
        ax.set_yticks(np.arange(-0.5, maze.rows, 1), minor=True)
        ax.grid(which="minor", color="#cccccc", linewidth=0.4)
        ax.tick_params(which="both", length=0, labelbottom=False, labelleft=False)
        shortest = panel.get("shortest") or []
        if shortest:
            ax.plot(
                [c[1] for c in shortest],
                [c[0] for c in shortest],
                color="red",
                linestyle="--",
                linewidth=1.5,
                label="A* shortest",
            )
        episode = panel.get("episode")
        if episode and episode.get("path"):
            trail = episode["path"]
            ax.plot(
                [c[1] for c in trail],
                [c[0] for c in trail],
                color="purple",
                linewidth=2.2,
                alpha=0.85,
                label="agent",
            )
            for obstacle in episode.get("obstacle_paths") or []:
                ax.plot(
                    [c[1] for c in obstacle],
                    [c[0] for c in obstacle],
                    color="goldenrod",
                    linewidth=0.8,
                    alpha=0.6,
                )
        for ob in maze.obstacles:
            ax.scatter(
                [ob.cell[1]],
                [ob.cell[0]],
                marker="s",
                s=60,
                color="gold",
                edgecolors="black",
                linewidths=0.5,
                zorder=3,
            )
        ax.scatter([maze.start[1]], [maze.start[0]], s=80, color="limegreen", edgecolors="black", zorder=4)
        ax.scatter([maze.goal[1]], [maze.goal[0]], s=80, color="red", edgecolors="black", zorder=4)
        ax.set_title(panel.get("label", shown_name(maze.name)), fontsize=9)
    handles, names = axes.flat[0].get_legend_handles_labels()
    if handles:
        fig.legend(handles, names, loc="lower center", ncol=len(handles), fontsize=8)
    fig.suptitle(title)
    fig.tight_layout(rect=(0, 0.04, 1, 0.97))
    save_figure(fig, path)
    return path


def relative_figures(study_dir: Path, paths: Iterable[Path]) -> list[str]:
    """Figure paths relative to the report, for markdown links."""
    return [os.path.relpath(p, study_dir).replace(os.sep, "/") for p in paths]
