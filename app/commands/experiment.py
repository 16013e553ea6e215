"""``experiment CONFIG --out DIR [--workers N] [--backend local|ray] [--ray-address ADDR]``.

Runs a whole study (``agents.study.runner``): every unfinished run, on worker processes or Ray;
then writes ``DIR/results.csv`` (``agents.study.results``), the figures in ``DIR/plots/`` and
``DIR/report.md`` (``agents.study.report``). The path figures (the paper's Figures 5–6: one test
path per maze, for each algorithm) are drawn with the app's ``MazeRenderer`` headless (SDL's
dummy video driver) and laid out with matplotlib; without pygame they fall back to a
matplotlib drawing.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path
from typing import Any

from agents.runs import interrupts
from agents.runs.interrupts import Interrupted
from agents.runs.lock import FolderLock
from app.commands import UserError
from app.commands.args import path_arg
from infra.names import label as shown_name
from infra.names import printable

#: What ``main.py --help`` says the command does.
HELP = "a whole study: runs, statistics, report, plots"


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The ``experiment`` command's arguments."""
    p.add_argument(
        "config", help="the study's YAML file (format ddqna-experiment/1), e.g. assets/experiments/paper.yaml"
    )
    p.add_argument(
        "--out",
        type=path_arg,
        required=True,
        help="the study folder: runs/, results.csv, report.md, plots/ (resumed if it exists)",
    )
    p.add_argument("--workers", type=int, default=None, help="parallel jobs (default: all cores)")
    p.add_argument(
        "--backend",
        choices=("local", "ray"),
        default="local",
        help="where jobs run: local processes or a Ray cluster",
    )
    p.add_argument(
        "--ray-address", default=None, help="address of a running Ray cluster (with --backend ray)"
    )
    p.add_argument(
        "--only",
        default=None,
        metavar="ALGOS",
        help="comma-separated algorithms to train now (e.g. ddqna,ppo); the report covers every finished run",
    )
    p.add_argument(
        "--report-only",
        action="store_true",
        help="train nothing: write the report from the runs that have finished",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar")


#: pixels per cell of a path figure panel
PANEL_CELL_PX = 24


def _renderer_panels(panels: list[dict[str, Any]]):
    """Each panel drawn by the app's renderer, as an RGB array; None when pygame is missing."""
    os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
    os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
    try:
        import pygame

        from app.ui.maze_view import MazeRenderer, render_maze_image  # pygame: the path figures only
    except ImportError:
        return None
    renderer = MazeRenderer()
    images = []
    for panel in panels:
        maze, episode = panel["maze"], panel.get("episode") or {}
        path = [tuple(c) for c in episode.get("path") or []] or None
        surface = render_maze_image(
            maze, PANEL_CELL_PX, path=path, shortest=panel.get("shortest"), renderer=renderer
        )
        images.append(pygame.surfarray.array3d(surface).swapaxes(0, 1).copy())
    return images


def draw_path_figure(out: Path, title: str, panels: list[dict[str, Any]]) -> Path:
    """One figure: a panel per maze with the test path, drawn by the renderer when possible."""
    # matplotlib and scipy: only when a figure is drawn
    from agents.study.report.figures import plot_path_panels
    from agents.study.report.figures import pyplot as _plt
    from agents.study.report.figures import save_figure as _save

    images = _renderer_panels(panels)
    if images is None:
        return plot_path_panels(out, title, panels)
    import math

    plt = _plt()
    cols = min(4, len(images))
    rows = math.ceil(len(images) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 3.5 * rows), squeeze=False)
    for ax in axes.flat:
        ax.axis("off")
    for ax, image, panel in zip(axes.flat, images, panels):
        ax.imshow(image, interpolation="nearest")
        ax.set_title(panel["label"], fontsize=9)
    fig.suptitle(title, fontsize=10)
    fig.text(
        0.5,
        0.005,
        "agent path purple · static A* shortest path red · start green · goal red · walls blue · dynamic obstacle yellow (start)",
        ha="center",
        va="bottom",
        fontsize=7 if cols < 3 else 8,
    )
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    _save(fig, out)
    return out


def path_figures(study_dir: Path, runs, cells) -> list[Path]:
    """``plots/paths-<cell>.png`` for every cell label: one test episode per maze from the
    cell's first seed (its first goal-reaching episode, else its first)."""
    import json

    # scipy and numpy: not loaded while the command line is parsed
    from agents.study.report import display, figure_path, pick_path_episode
    from sim.astar import shortest_path

    by_name = {r.name: r for r in runs}
    written = []
    taken: set[Path] = set()
    for label in dict.fromkeys(c.cell for c in cells):
        panels = []
        for cell in (c for c in cells if c.cell == label):
            record = min(cell.runs, key=lambda r: r.seed)
            run = by_name[record.name]
            try:
                data = json.loads((record.path / "test_episodes.json").read_text(encoding="utf-8"))
            except (OSError, ValueError):
                continue
            episode = pick_path_episode(data.get("episodes", []))
            if episode is None:
                continue
            shortest = shortest_path(run.maze.walls, run.maze.start, run.maze.goal)  # as the app draws it
            outcome = episode.get("reason", "?")
            panels.append(
                {
                    "maze": run.maze,
                    "episode": episode,
                    "shortest": shortest,
                    "label": f"{shown_name(cell.maze)} (seed {record.seed}): {outcome}, {episode.get('steps')} steps"
                    + (f" / A* {len(shortest) - 1}" if shortest else ""),
                }
            )
        if panels:
            written.append(
                draw_path_figure(
                    figure_path(
                        study_dir / "plots", "paths", label.replace(" ", "_").replace("=", ""), taken
                    ),
                    f"{display(label)}: a test episode per maze (like the paper's Figures 5–6)",
                    panels,
                )
            )
    return written


def run(args) -> int:
    """Run the study, then write results.csv, the plots and report.md."""
    from agents.study.config import load_study  # numpy and yaml: not loaded while the command line is parsed

    if args.workers is not None and args.workers < 1:
        raise UserError(f"--workers {args.workers}: use 1 or more")
    if args.ray_address and args.backend != "ray":
        raise UserError("--ray-address needs --backend ray")
    if not str(args.out).strip():  # Path("") is the current folder: runs/, plots/, report.md would land there
        raise UserError("--out is empty: name the study folder, e.g. --out saves/studies/NAME")
    study = load_study(args.config)
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise UserError(f"--out {args.out}: exists and is not a folder")
    only = _only_algos(args, study)
    with FolderLock(out, depth=3):  # one study process per folder; leftover temporary files go
        return _run_locked(args, study, out, only)


def _only_algos(args, study) -> set[str] | None:
    """The algorithms ``--only`` / ``--report-only`` train now (None: all), checked before
    the study folder is made."""
    only = None
    if getattr(args, "report_only", False):
        only = set()
    elif getattr(args, "only", None) is not None:
        only = {name.strip() for name in args.only.split(",") if name.strip()}
        if not only:  # "" trained every algorithm: what was meant is not known
            raise UserError(
                f"--only {args.only!r} names no algorithm; give some of {', '.join(study.algo_names)} "
                "(or --report-only to train nothing)"
            )
        unknown = sorted(only - set(study.algo_names))
        if unknown:
            raise UserError(
                f"--only {args.only}: {', '.join(unknown)} is not an algorithm of this study ({', '.join(study.algo_names)})"
            )
    return only


def _run_locked(args, study, out: Path, only: set[str] | None) -> int:
    """The study, its statistics, plots and report, with ``out`` locked."""
    # Importing torch runs Python code from C++ (torch.distributed's init): a Ctrl+C raised in
    # there became a C++ exception nothing caught, and the process aborted (SIGABRT) with a
    # page of C++ and Python frames. Inside, a signal only sets a flag, raised once imported.
    with interrupts.deferred():
        from agents.study import report as rep
        from agents.study import results as stats
        from agents.study.runner import run_study

    try:
        outcome = run_study(
            study,
            out,
            workers=args.workers,
            backend=args.backend,
            ray_address=args.ray_address,
            progress=not getattr(args, "quiet", False),
            only_algos=only,
        )
    except KeyboardInterrupt as exc:  # a library's own KeyboardInterrupt (Ray's) too, not only ours
        # every run folder written so far is complete (test.json last); a re-run skips them
        raise Interrupted(
            printable(
                f"{str(exc) or 'interrupted'}: finished runs are kept in {out / 'runs'}; run the same command to continue"
            )
        ) from None

    started = time.perf_counter()
    records, missing = stats.load_records(outcome.runs)
    stats.write_results_csv(out / "results.csv", records)
    cells = stats.build_cells(records)
    t_stats = time.perf_counter() - started
    figures: list[Path] = []
    if records:
        figures += rep.plot_learning_curves(out / "plots", cells)
        figures.append(rep.plot_goal_bars(out / "plots", cells))
        t_plots = time.perf_counter() - started - t_stats
        figures += path_figures(out, outcome.runs, cells)
    else:
        t_plots = 0.0
    t_paths = time.perf_counter() - started - t_stats - t_plots
    import json

    study_json = json.loads(outcome.study_json.read_text(encoding="utf-8"))
    extra = {"statistics": t_stats, "plots": t_plots, "path figures": t_paths}
    text = rep.build_report(
        title=study.name,
        description=study.description,
        config_path=str(args.config),
        tables=study.tables,
        records=records,
        cells=cells,
        study_json=study_json,
        missing=missing,
        figures=rep.relative_figures(out, figures),
        extra_times=extra,
        seeds=len(study.seeds),
        episodes=study.episodes,
        test_episodes=study.test_episodes,
        settings=study.settings,
    )
    rep.write_report(out / "report.md", text)
    study_json["report_seconds"] = time.perf_counter() - started
    from agents.runs.folder import write_json  # torch comes with it: not at parse time

    write_json(outcome.study_json, study_json)
    print(
        printable(
            f"{study.name}: {outcome.done} runs done, {outcome.skipped} skipped, wall {rep.duration(outcome.wall_seconds)}; "
            f"wrote {out / 'report.md'}, {out / 'results.csv'} and {len(figures)} figures in {out / 'plots'}"
        )
    )
    if outcome.failures:
        # a job that failed in one line met the disk or a refused file (a bug prints a
        # traceback): that is exit 2, as the same error of any other command
        environment = all("\n" not in text.strip() for _index, text in outcome.failures)
        print(
            f"{len(outcome.failures)} jobs failed (see above); "
            + ("make room or fix what is named, then " if environment else "")
            + "re-run the same command to retry them",
            file=sys.stderr,
        )
        return 2 if environment else 1
    return 0
