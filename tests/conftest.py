"""Shared test helpers: the project root, a builder for small hand-made mazes, one torch
thread per test process and the Hypothesis profiles."""

from __future__ import annotations

import os
import signal
import sys
from pathlib import Path
from typing import Callable

# One torch/OpenMP thread in every test process (each pytest-xdist worker included) and in the
# processes the tests start, which inherit the environment: the suite runs one process per core,
# and a second intra-op thread per process only makes the processes spin against each other.
for _name in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
    os.environ[_name] = "1"
os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
# The app's settings file (app.core.settings) of a test run is never the user's own.
os.environ.setdefault(
    "DDQNA_MAZE_LAB_SETTINGS",
    os.path.join(__import__("tempfile").mkdtemp(prefix="ddqna-settings-"), "s.yaml"),
)
if "torch" in sys.modules:  # a plugin imported it before this file: tell it too
    sys.modules["torch"].set_num_threads(1)
# A suite started in the background (nohup, `cmd &` in a script) inherits SIGINT ignored, and so
# would every process it starts (the program keeps an ignored signal ignored, as nohup asks):
# the Ctrl+C tests then signal children that cannot hear it. They stand for a terminal's start.
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)

import pytest  # noqa: E402
from hypothesis import settings  # noqa: E402

# Property tests take their example count from the profile: a quick one by default, the full
# count where CI sets CI=true. Every profile is derandomized, so a failure reproduces.
settings.register_profile("dev", max_examples=25, deadline=None, derandomize=True, database=None)
settings.register_profile("ci", max_examples=100, deadline=None, derandomize=True, database=None)
settings.load_profile(
    os.environ.get("HYPOTHESIS_PROFILE") or ("ci" if os.environ.get("CI") == "true" else "dev")
)

#: The repository root (the folder holding main.py); tests run subprocesses from here.
ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from sim.maze import Maze  # noqa: E402  (needs ROOT on sys.path)


def maze_from_rows(
    rows: list[str] | str,
    *,
    motion: str | None = None,
    obstacles: list[dict] | None = None,
    name: str = "test",
    seed: int | None = None,
) -> Maze:
    """A validated maze from text rows (``.#SGO``).

    ``motion`` sets the motion model of every ``O`` (default ``random_walk``); ``obstacles``
    is the YAML ``dynamic_obstacles`` list for per-obstacle overrides (wins over ``motion``).
    """
    if isinstance(rows, str):
        rows = [line.strip() for line in rows.strip().splitlines()]
    data: dict = {"format": "ddqna-maze/1", "name": name, "grid": list(rows)}
    if seed is not None:
        data["seed"] = seed
    overrides = {tuple(o["cell"]): dict(o) for o in obstacles or []}
    if motion is not None:
        for r, row in enumerate(rows):
            for c, ch in enumerate(row):
                if ch == "O":
                    overrides.setdefault((r, c), {"cell": [r, c], "motion": motion})
    if overrides:
        data["dynamic_obstacles"] = list(overrides.values())
    return Maze.from_dict(data, source="<test>", default_name=name)


@pytest.fixture(scope="session")
def root() -> Path:
    """The repository root."""
    return ROOT


@pytest.fixture(scope="session")
def make_maze() -> Callable[..., Maze]:
    """``make_maze(rows, motion=..., obstacles=...)``: see ``maze_from_rows``."""
    return maze_from_rows


@pytest.fixture(scope="session")
def worked() -> Maze:
    """The design contract's worked reward example (``S...`` / ``.#..`` / ``...O`` / ``...G``);
    the obstacle at (2, 3) is static."""
    return maze_from_rows(["S...", ".#..", "...O", "...G"], motion="static")


@pytest.fixture(scope="session")
def trained_run(tmp_path_factory) -> Path:
    """One tiny trained DDQNA run on env-01 (``tests/test_cli_agents.py``'s ``train_tiny_run``
    with 5 test episodes and a checkpoint every 10 episodes), trained once per test process.
    Shared: a test that changes files works on a copy."""
    from test_cli_agents import train_tiny_run

    out = train_tiny_run(
        tmp_path_factory.mktemp("runs") / "r", "--test-episodes", "5", "--checkpoint-every", "10"
    )
    assert (out / "checkpoint" / "checkpoint.pt").is_file()
    return out


#: the shipped smoke study: 2 mazes x (ddqna, ppo) x 2 seeds, 40 episodes each
SMOKE = ROOT / "assets" / "experiments" / "smoke.yaml"


def smoke_on_env_01(folder: Path) -> Path:
    """The smoke study cut to its first maze (env-01: its 2 DDQNA and 2 PPO runs), written in
    ``folder``. A run's numbers do not depend on the runs beside it (its stack, its workers), so
    each of its runs must equal the same run of ``smoke_dir``: the tests that stop or move a
    study run this half and compare it with the whole."""
    import yaml

    study = yaml.safe_load(SMOKE.read_text())
    first = study["mazes"][0]
    assert first.endswith("env-01.yaml"), first
    study.update(name="smoke-env-01", mazes=[str(ROOT / first)])
    path = folder / "smoke-env-01.yaml"
    path.write_text(yaml.safe_dump(study, sort_keys=False))
    return path


@pytest.fixture(scope="session")
def smoke_dir(tmp_path_factory) -> Path:
    """The smoke study run once, uninterrupted, on the local backend with 2 workers: the
    reference the study tests (resume, kill, Ray) compare with. Shared: copy it to change it.
    Its users carry ``xdist_group("smoke")`` so one pytest-xdist worker runs it once."""
    from inprocess import run_main

    out = tmp_path_factory.mktemp("smoke") / "study"
    result = run_main("experiment", str(SMOKE), "--out", str(out), "--workers", "2")
    assert result.returncode == 0, result.stderr[-3000:]
    return out
