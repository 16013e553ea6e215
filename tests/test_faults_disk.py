"""A full disk while torch writes (F1): reported as the disk error it is, with the path.

``torch.save`` turned the ``OSError`` of a full disk into ``RuntimeError: [enforce fail at
inline_container.cc:672] . unexpected pos 64 vs 0`` (a traceback, exit 1). Here the file
the atomic writer opens refuses writes past a few hundred bytes, as a full disk does; a
real tiny tmpfs is used too where mounting is allowed (root).
"""

from __future__ import annotations

import errno
import os
import shutil
import subprocess
from pathlib import Path

import pytest
import torch
from inprocess import run_main
from test_cli_agents import ENV01, SMALL

import infra.fileio
from infra.tensorfile import load_weights, save_tensors, save_weights

_real_open = open


class FullDisk:
    """A binary file whose writes fail with ENOSPC once ``room`` bytes were written."""

    def __init__(self, handle, room: int):
        self.handle, self.room = handle, room

    def write(self, data) -> int:
        size = len(memoryview(data).cast("B"))
        if size > self.room:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        self.room -= size
        return self.handle.write(data)

    def __getattr__(self, name):
        return getattr(self.handle, name)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.handle.close()


def fill_up(monkeypatch, fragment: str, room: int = 200) -> None:
    """Writes through ``infra.fileio`` to files whose name holds ``fragment`` hit a full disk."""

    def fake_open(path, mode="r", *args, **kwargs):
        handle = _real_open(path, mode, *args, **kwargs)
        return FullDisk(handle, room) if fragment in str(path) and "w" in mode else handle

    monkeypatch.setattr(infra.fileio, "open", fake_open, raising=False)


def temporaries(folder: Path) -> list[Path]:
    return [p for p in folder.rglob(".*") if ".tmp" in p.name]


def test_save_tensors_raises_the_disk_error_and_keeps_the_old_file(tmp_path, monkeypatch):
    path = tmp_path / "model.pt"
    old = {"layers.0.weight": torch.ones(2, 2)}
    save_weights(path, old)
    fill_up(monkeypatch, "model.pt")
    with pytest.raises(OSError) as caught:
        save_weights(path, {"layers.0.weight": torch.zeros(300, 300)})
    assert caught.value.errno == errno.ENOSPC and caught.value.filename == str(path)
    assert torch.equal(load_weights(path)["layers.0.weight"], old["layers.0.weight"])
    assert not temporaries(tmp_path)


def test_other_torch_errors_are_not_taken_for_a_full_disk(tmp_path):
    with pytest.raises(Exception) as caught:
        save_tensors(tmp_path / "x.pt", {"f": lambda: 0})  # not picklable
    assert not isinstance(caught.value, OSError) and not (tmp_path / "x.pt").exists()


def test_train_whose_checkpoint_hits_a_full_disk_says_so_in_one_line(tmp_path, monkeypatch):
    fill_up(monkeypatch, "checkpoint.pt")
    out = tmp_path / "run"
    proc = run_main(
        "train", ENV01, "--out", str(out), "--algo", "ddqna", "--episodes", "6", "--checkpoint-every", "2",
        "--quiet", "--test-episodes", "0", *SMALL,
    )  # fmt: skip
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    assert proc.returncode == 2 and len(lines) == 1, proc.stderr
    assert "checkpoint.pt" in lines[0] and "No space left on device" in lines[0], lines
    assert "enforce fail" not in proc.stderr and not temporaries(out)


@pytest.fixture
def tiny_disk(tmp_path):
    """A 256 KiB tmpfs at ``tmp_path/disk`` (root only; skipped elsewhere)."""
    disk = tmp_path / "disk"
    disk.mkdir()
    if os.geteuid() != 0 or shutil.which("mount") is None:
        pytest.skip("mounting a tmpfs needs root")
    proc = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", "size=256k", "tmpfs", str(disk)], capture_output=True
    )
    if proc.returncode != 0:
        pytest.skip("cannot mount a tmpfs here")
    try:
        yield disk
    finally:
        subprocess.run(["umount", "-l", str(disk)], capture_output=True)


def test_a_real_full_disk_under_torch_save(tiny_disk):
    path = tiny_disk / "model.pt"
    with pytest.raises(OSError) as caught:
        save_weights(path, {"big": torch.zeros(1024, 1024)})  # 4 MiB into 256 KiB
    assert caught.value.errno == errno.ENOSPC and caught.value.filename == str(path)
    assert not path.exists() and not temporaries(tiny_disk)


def test_a_study_job_that_hits_a_full_disk_says_so_in_one_line(tmp_path, monkeypatch):
    """Under ``ulimit -f 16`` a job's ``plots/learning.png`` failed with ``File too large``: the
    study printed a page of PIL's traceback for it, as for a bug."""
    import yaml

    import agents.study.backends as backends

    def too_large(payload, _queue=None):
        raise OSError(errno.EFBIG, os.strerror(errno.EFBIG), "/tmp/ddqna-job-1-x/plots/learning.png")

    monkeypatch.setattr(backends, "execute_job", too_large)
    config = tmp_path / "study.yaml"
    config.write_text(
        yaml.safe_dump(
            {
                "format": "ddqna-experiment/1",
                "name": "full",
                "mazes": [str(ENV01)],
                "algos": ["ddqna"],
                "seeds": 1,
                "episodes": 2,
            }
        )
    )
    proc = run_main("experiment", str(config), "--out", str(tmp_path / "out"), "--workers", "1", "--quiet")
    assert proc.returncode == 2 and "Traceback" not in proc.stderr, proc.stderr  # a disk error: 2
    failed = [line for line in proc.stderr.splitlines() if "failed" in line]
    assert (
        failed[0] == "job 0 (env-01__ddqna__s0) failed: /tmp/ddqna-job-1-x/plots/learning.png: File too large"
    )
    assert (
        failed[1]
        == "1 jobs failed (see above); make room or fix what is named, then re-run the same command to retry them"
    )
