"""Every write stays inside the folder a command was given, through no link (``infra.confine``).

A run or study folder someone hands over can hold links (tar and zip keep them; ``.lock`` is
hidden). Before, ``DIR/.lock`` pointing at a user's file had its content replaced by a PID
(6 of 6 commands, even when the command then refused), ``DIR/jobs`` pointing elsewhere made
a study delete ``elsewhere/job-0``, and ``RUN/plots``, ``RUN/checkpoint`` and
``DIR/runs/<run>`` were written through. Here a link is planted at each of those places:
the command refuses in one line naming the link, and nothing outside changes.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
import yaml
from inprocess import run_main
from test_cli_agents import ENV01

from infra import confine

TINY = "--set hidden=16 --set batch_size=16 --set learning_starts=16 --set max_steps=30".split()
TINY_SETTINGS = {"hidden": 16, "batch_size": 16, "learning_starts": 16, "max_steps": 30}


def snapshot(folder: Path) -> dict[str, bytes | str]:
    """Every entry under ``folder`` (links as their target, files as their bytes)."""
    out: dict[str, bytes | str] = {}
    for path in sorted(folder.rglob("*")):
        rel = str(path.relative_to(folder))
        if path.is_symlink():
            out[rel] = f"-> {path.readlink()}"
        elif path.is_file():
            out[rel] = path.read_bytes()
        else:
            out[rel] = "dir"
    return out


def refused_naming(proc, link: Path) -> None:
    """Exit 2, one line on stderr that names the link."""
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 2, proc.stderr
    assert len(lines) == 1 and str(link) in lines[0] and "symbolic link" in lines[0], proc.stderr


@pytest.fixture
def victim(tmp_path) -> Path:
    """A user's folder the planted links point into, with a file each write could hit."""
    folder = tmp_path / "elsewhere"
    (folder / "job-0").mkdir(parents=True)
    for name in ("keep.txt", "learning.png", "checkpoint.pt", "job-0/keep.txt", "run.yaml"):
        (folder / name).write_text(f"the user's {name}\n")
    return folder


def tiny_study(tmp_path: Path) -> Path:
    config = tmp_path / "study.yaml"
    config.write_text(
        yaml.safe_dump(
            {
                "format": "ddqna-experiment/1",
                "name": "links",
                "mazes": [str(ENV01)],
                "algos": ["ddqna"],
                "seeds": 1,
                "episodes": 2,
                "test_episodes": 1,
                "settings": TINY_SETTINGS,
            }
        )
    )
    return config


def copy_run(trained_run: Path, to: Path) -> Path:
    shutil.copytree(trained_run, to, symlinks=True)
    (to / ".lock").unlink(missing_ok=True)
    return to


@pytest.mark.parametrize(
    "command", ["test-run", "test-planner", "test-shipped", "train", "resume", "experiment"]
)
def test_a_lock_link_is_refused_by_every_command_that_locks(command, tmp_path, victim, trained_run):
    out = copy_run(trained_run, tmp_path / "run") if command in ("test-run", "resume") else tmp_path / "out"
    out.mkdir(exist_ok=True)
    (out / ".lock").symlink_to(victim / "keep.txt")
    before = snapshot(victim)
    argv = {
        "test-run": ["test", str(out), "--episodes", "1"],
        "test-planner": ["test", "astar-static", "--maze", str(ENV01), "--episodes", "1", "--out", str(out)],
        "test-shipped": ["test", "seeing-agent", "--episodes", "1", "--out", str(out)],
        "train": ["train", str(ENV01), "--episodes", "2", "--quiet", "--out", str(out), *TINY],
        "resume": ["train", "--resume", str(out), "--quiet"],
        "experiment": ["experiment", str(tiny_study(tmp_path)), "--out", str(out), "--workers", "1"],
    }[command]
    proc = run_main(*argv)
    refused_naming(proc, out / ".lock")
    assert snapshot(victim) == before
    assert not confine._ROOTS  # the refused lock registered no folder


def test_a_study_whose_jobs_folder_is_a_link_deletes_nothing_there(tmp_path, victim):
    out = tmp_path / "study"
    out.mkdir()
    (out / "jobs").symlink_to(victim)
    before = snapshot(victim)
    proc = run_main("experiment", str(tiny_study(tmp_path)), "--out", str(out), "--workers", "1", "--quiet")
    assert snapshot(victim) == before  # rmtree took elsewhere/job-0 with the user's file in it
    assert proc.returncode == 2 and "Traceback" not in proc.stderr, proc.stderr
    assert f"{out / 'jobs'}: is a symbolic link" in proc.stderr


def test_a_study_whose_run_folder_is_a_link_writes_nothing_there(tmp_path, victim):
    out = tmp_path / "study"
    (out / "runs").mkdir(parents=True)
    link = out / "runs" / "env-01__ddqna__s0"
    link.symlink_to(victim)
    before = snapshot(victim)
    proc = run_main("experiment", str(tiny_study(tmp_path)), "--out", str(out), "--workers", "1", "--quiet")
    assert snapshot(victim) == before
    assert proc.returncode == 2 and "Traceback" not in proc.stderr, proc.stderr
    assert f"{link}: is a symbolic link" in proc.stderr


def test_a_study_whose_runs_folder_is_a_link_is_refused_at_once(tmp_path, victim):
    out = tmp_path / "study"
    out.mkdir()
    (out / "runs").symlink_to(victim)
    before = snapshot(victim)
    proc = run_main("experiment", str(tiny_study(tmp_path)), "--out", str(out), "--workers", "1", "--quiet")
    refused_naming(proc, out / "runs")
    assert snapshot(victim) == before


@pytest.mark.parametrize("place", ["plots", "checkpoint"])
def test_a_restart_through_a_linked_subfolder_is_refused(place, tmp_path, victim, trained_run):
    run = copy_run(trained_run, tmp_path / "run")
    shutil.rmtree(run / place)
    (run / place).symlink_to(victim)
    before = snapshot(victim)
    proc = run_main("train", "--resume", str(run), "--restart", "--quiet")
    refused_naming(proc, run / place)
    assert snapshot(victim) == before  # learning.png was replaced, checkpoint.pt written


def test_a_new_run_never_checkpoints_through_a_linked_folder(tmp_path, victim):
    out = tmp_path / "run"
    out.mkdir()
    (out / "checkpoint").symlink_to(victim)
    before = snapshot(victim)
    proc = run_main(
        "train", str(ENV01), "--episodes", "4", "--checkpoint-every", "2", "--test-episodes", "1",
        "--quiet", "--out", str(out), *TINY,
    )  # fmt: skip
    refused_naming(proc, out / "checkpoint")
    assert snapshot(victim) == before


def test_the_rule_itself(tmp_path):
    """Links at or above the folder given are the user's; below it, refused; outside every
    folder given nothing is checked (a maze saved through a link the user made)."""
    (tmp_path / "real").mkdir()
    (tmp_path / "given").symlink_to(tmp_path / "real")
    (tmp_path / "real" / "sub").symlink_to(tmp_path)
    with confine.confined_to(tmp_path / "given"):
        confine.check_path(tmp_path / "given" / "a" / "b.txt")  # missing parts: made as folders
        with pytest.raises(confine.LinkError) as caught:
            confine.check_path(tmp_path / "given" / "sub" / "x")
        assert caught.value.filename == str(tmp_path / "given" / "sub")
        with pytest.raises(confine.LinkError):
            confine.remove_tree(tmp_path / "given" / "sub")
        confine.remove_tree(tmp_path / "given" / "sub", quiet=True)
        assert (tmp_path / "real" / "sub").is_symlink()
    confine.check_path(tmp_path / "given" / "sub" / "x")  # no folder given: the user's links
    with pytest.raises(confine.LinkError):
        confine.remove_tree(tmp_path / "given" / "sub")  # rmtree never starts at a link
