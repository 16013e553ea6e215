"""A full disk and a read-only file system, for real: a tiny tmpfs is mounted and filled.

Every command (train, test, screenshot, experiment) must fail with one line naming the file
it could not write, exit 2, leave the previous file as it was and no temporary file; a train
stopped that way is finished by ``--resume`` once there is room, with the same weights as a
run on a roomy disk. Mounting needs root (CAP_SYS_ADMIN); elsewhere these tests are skipped.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import pytest
from inprocess import run_main as main_py  # the real entry point, without a subprocess's imports
from test_cli_agents import ENV01, SMALL
from test_interrupts import one_line, same_run

TRAIN = ["--algo", "ddqna", "--episodes", "20", "--seed", "1", "--quiet", "--test-episodes", "5", *SMALL]


@pytest.fixture
def small_disk(tmp_path):
    """A 1 MiB tmpfs mounted at ``tmp_path/disk`` (unmounted afterwards)."""
    disk = tmp_path / "disk"
    disk.mkdir()
    if os.geteuid() != 0 or shutil.which("mount") is None:
        pytest.skip("mounting a tmpfs needs root")
    proc = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", "size=1m", "tmpfs", str(disk)], capture_output=True, text=True
    )
    if proc.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {proc.stderr.strip()}")
    try:
        yield disk
    finally:
        subprocess.run(["umount", "-l", str(disk)], capture_output=True)


def fill(disk: Path, leave_kb: int = 0) -> Path:
    """Fill ``disk`` up to ``leave_kb`` KiB of free space; returns the filler file."""
    filler = disk / "filler"
    stat = os.statvfs(disk)
    free = stat.f_bavail * stat.f_frsize - leave_kb * 1024
    with open(filler, "ab") as handle:
        try:
            handle.write(b"\0" * max(0, free))
        except OSError:
            pass  # full: exactly what we want
    return filler


def temporaries(folder: Path) -> list[Path]:
    """Temporary files the atomic writer makes, anywhere under ``folder``."""
    return [p for p in folder.rglob(".*") if ".tmp" in p.name]


def assert_names_a_file(
    proc: subprocess.CompletedProcess, folder: Path, reason: str = "No space left on device"
) -> None:
    """Exit 2 and one line naming a path under ``folder`` and the reason."""
    assert proc.returncode == 2, proc.stdout + proc.stderr
    lines = [
        line for line in one_line(proc.stderr) if "already finished;" not in line
    ]  # experiment's start line
    assert (
        len(lines) == 1 and str(folder) in lines[0] and reason in lines[0] and "Traceback" not in proc.stderr
    ), proc.stderr


@pytest.mark.slow
@pytest.mark.parametrize("leave_kb", [16, 64])
def test_train_on_a_full_disk_then_resume_loses_nothing(small_disk, tmp_path, leave_kb):
    filler = fill(small_disk, leave_kb)
    out = small_disk / "run"
    assert_names_a_file(main_py("train", ENV01, "--out", str(out), *TRAIN), small_disk)
    assert not temporaries(small_disk)
    filler.unlink()
    again = (
        main_py("train", "--resume", str(out), "--quiet")
        if (out / "run.yaml").exists()
        else main_py("train", ENV01, "--out", str(out), *TRAIN)
    )
    assert again.returncode == 0, again.stderr
    straight = tmp_path / "straight"
    assert main_py("train", ENV01, "--out", str(straight), *TRAIN).returncode == 0
    assert same_run(out, straight) and (out / "test.json").is_file()


def test_screenshot_on_a_full_or_read_only_disk_keeps_the_old_png(small_disk):
    shot = small_disk / "shot.png"
    assert main_py("--no-display", "screenshot", ENV01, "--out", str(shot), "--cell", "8").returncode == 0
    good = shot.read_bytes()
    filler = fill(small_disk)
    assert_names_a_file(
        main_py("--no-display", "screenshot", ENV01, "--out", str(shot), "--cell", "40"), shot
    )
    assert shot.read_bytes() == good and not temporaries(small_disk)
    filler.unlink()
    subprocess.run(["mount", "-o", "remount,ro", str(small_disk)], check=True)
    assert_names_a_file(
        main_py("--no-display", "screenshot", ENV01, "--out", str(shot), "--cell", "40"),
        shot,
        "Read-only file system",
    )
    assert shot.read_bytes() == good


def test_test_and_experiment_on_a_full_disk(small_disk, tmp_path):
    run = small_disk / "run"
    assert main_py("train", ENV01, "--out", str(run), *TRAIN).returncode == 0
    old = (run / "test.json").read_bytes()
    fill(small_disk)
    assert_names_a_file(main_py("test", str(run), "--episodes", "50"), run)
    assert (run / "test.json").read_bytes() == old and not temporaries(small_disk)
    study = tmp_path / "study.yaml"
    study.write_text(
        f"format: ddqna-experiment/1\nmazes: [{ENV01}]\nalgos: [ddqna]\nseeds: 1\nepisodes: 5\ntest_episodes: 2\n"
    )
    assert_names_a_file(
        main_py("experiment", str(study), "--out", str(small_disk / "study"), "--workers", "1", "--quiet"),
        small_disk,
    )
    assert not (small_disk / "study" / "study.json").exists()
    assert not temporaries(small_disk)
