"""The report's time section: the runner's wall time and where the workers' time went."""

from __future__ import annotations

import math
from typing import Any

from agents.study.report.markdown import DASH, display, duration, table
from agents.study.results import RunRecord


def time_section(study_json: dict[str, Any], records: list[RunRecord], extra: dict[str, float]) -> list[str]:
    """Where the study's time went: wall time per session, worker time per algorithm."""
    out = ["## Time: where it went\n"]
    sessions = study_json.get("sessions", [])
    wall = study_json.get("wall_seconds", math.nan)
    line = f"Runner wall time **{duration(wall)}**"
    if len(sessions) > 1:
        line += (
            f" over {len(sessions)} sessions ("
            + ", ".join(
                f"{duration(s.get('wall_seconds', 0))} on {s.get('backend')} × {s.get('workers')}"
                for s in sessions
            )
            + ")"
        )
    elif sessions:
        line += f" on the {sessions[0].get('backend')} backend with {sessions[0].get('workers')} workers"
    batches, sb3 = study_json.get("batches", 0), study_json.get("sb3_jobs", 0)
    line += (
        f"; {batches} stacked DQN batch{'es' if batches != 1 else ''} (≤ {study_json.get('stack', '?')} runs each) "
        f"and {sb3} SB3 job{'s' if sb3 != 1 else ''}."
    )
    out.append(line + "\n")
    if extra:
        out.append("After the runs: " + ", ".join(f"{k} {duration(v)}" for k, v in extra.items()) + ".\n")
    split = study_json.get("per_algo", {})
    if split:
        steps: dict[str, list[float]] = {}
        for r in records:
            s = steps.setdefault(r.algo, [0.0, 0.0])
            s[0] += float(r.train.get("env_steps", 0) or 0)
        rows = []
        for algo, e in split.items():
            rows.append(
                [
                    display(algo),
                    str(e["runs"]),
                    str(e["jobs"]),
                    duration(e["job_seconds"]),
                    f"{100 * e['share']:.1f} %",
                    duration(e["train_seconds"]),
                    duration(e.get("import_seconds", 0.0)),
                    duration(e.get("test_and_files_seconds", 0.0)),
                    f"{steps.get(algo, [0])[0] / e['train_seconds']:.0f}"
                    if e["train_seconds"] > 0 and algo in steps
                    else DASH,
                ]
            )
        out.append(
            "Worker time per algorithm (every job executed, in every session). A stacked batch trains its runs together, so its "
            "training time counts once for all of them; *start-up* is a worker's first imports (torch and the trainer are imported once, by the fork server the workers "
            "start from, where there is one); *test + files* covers the test "
            "episodes, plots and run files. *Env steps/s* is training env steps of all the algorithm's runs over its training time.\n"
        )
        out.append(
            table(
                [
                    "Algorithm",
                    "Runs",
                    "Jobs",
                    "Worker time",
                    "Share",
                    "Training",
                    "Start-up",
                    "Test + files",
                    "Env steps/s",
                ],
                rows,
            )
            + "\n"
        )
    return out
