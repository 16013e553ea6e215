"""Refusals that are whole: checked before anything is written, and saying the right thing.

Each test failed on the code before it: a family join longer than 255 characters ("File name
too long") and the maze-cell limit checked part by part; ``--init-from`` a run still training
("model.pt: missing"), a refused ``--init-from`` that left ``.lock`` and ``run.yaml`` in
``--out``, and a resume that started again from whatever ``src`` its working folder held; a
refused ``test`` that made ``--out`` with a ``.lock``; ``--set episodes=abc`` dropped beside
``--episodes``; ``experiment --only ""`` training every algorithm; ``test --mazes ""`` testing
the run's own maze; a full disk in a study job that advised ``train --resume`` of a scratch
folder and exited 1.
"""

from __future__ import annotations

import errno
import os
import shutil
from pathlib import Path

import pytest
import torch
from inprocess import run_main
from test_cli_agents import ENV01
from test_write_rule import TINY, tiny_study

from agents.runs.lock import FolderLock
from sim.families import MAX_FAMILY_CELLS, parse_family
from sim.maze import MazeError

ENV02 = str(Path(ENV01).with_name("env-02.yaml"))


def one_line_refusal(proc, *fragments: str) -> str:
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 2 and len(lines) == 1, proc.stderr
    assert all(f in lines[0] for f in fragments), lines[0]
    return lines[0]


def test_a_join_of_many_specs_longer_than_a_file_name_is_read():
    spec = "+".join(f"random:5x5:count=2:seed={10 * i}" for i in range(20))
    assert len(spec) > 255
    assert len(parse_family(spec)) == 40


def test_the_cell_limit_holds_for_the_whole_join_before_anything_is_generated():
    part_cells = 244 * 64 * 64
    assert part_cells < MAX_FAMILY_CELLS  # each part alone is allowed
    spec = "+".join(f"random:64x64:count=244:seed={1000 * i}" for i in range(8))
    with pytest.raises(MazeError, match="7,995,392 cells"):
        parse_family(spec)


def train(out: Path, *extra: str, cwd: Path | None = None):
    return run_main(
        "train", ENV01, "--episodes", "6", "--test-episodes", "1", "--quiet", "--out", str(out), *TINY, *extra,
        cwd=cwd,
    )  # fmt: skip


@pytest.fixture(scope="module")
def source(tmp_path_factory) -> Path:
    """A tiny finished run to start from (on env-01), and another one's folder beside it."""
    root = tmp_path_factory.mktemp("sources")
    assert train(root / "src").returncode == 0
    other = root / "other"
    assert train(other, "--seed", "7").returncode == 0
    return root / "src"


def test_init_from_a_run_still_training_names_the_process(tmp_path, source):
    busy = tmp_path / "busy"
    busy.mkdir()
    shutil.copy(source / "run.yaml", busy / "run.yaml")  # a run before its first model.pt
    with FolderLock(busy):
        proc = train(tmp_path / "new", "--init-from", str(busy))
    one_line_refusal(proc, f"in use by process {os.getpid()}")
    assert not (tmp_path / "new").exists()


def test_a_refused_init_from_leaves_nothing_in_out(tmp_path, source):
    out = tmp_path / "new"
    proc = train(out, "--init-from", str(source), "--set", "hidden=32")
    one_line_refusal(proc, "does not fit", "width 32")
    assert not out.exists()  # a .lock and a run.yaml stayed, and the corrected command was refused
    assert train(out, "--init-from", str(source)).returncode == 0


def weights(run: Path) -> dict[str, torch.Tensor]:
    return torch.load(run / "model.pt", weights_only=True)


def same(a: dict[str, torch.Tensor], b: dict[str, torch.Tensor]) -> bool:
    return a.keys() == b.keys() and all(torch.equal(a[k], b[k]) for k in a)


@pytest.mark.slow
def test_a_resume_starts_from_the_very_start_it_began_from(tmp_path, source):
    here, there = tmp_path / "here", tmp_path / "there"
    shutil.copytree(source, here / "src")
    shutil.copytree(source.parent / "other", there / "src")  # another run under the same name
    run = tmp_path / "run"
    assert train(run, "--init-from", "src", cwd=here).returncode == 0
    first = weights(run)
    assert (run / "start" / "model.pt").read_bytes() == (source / "model.pt").read_bytes()
    # from another working folder, whose src is another run: the kept copy is used
    proc = run_main("train", "--resume", str(run), "--restart", "--quiet", cwd=there)
    assert proc.returncode == 0, proc.stderr
    assert same(weights(run), first)
    # the source removed: the resume needs nothing outside its folder
    shutil.rmtree(here / "src")
    assert run_main("train", "--resume", str(run), "--restart", "--quiet", cwd=here).returncode == 0
    assert same(weights(run), first)


def test_a_changed_copy_of_the_start_is_refused(tmp_path, source):
    run = tmp_path / "run"
    assert train(run, "--init-from", str(source)).returncode == 0
    shutil.copy(source.parent / "other" / "model.pt", run / "start" / "model.pt")
    proc = run_main("train", "--resume", str(run), "--restart", "--quiet")
    one_line_refusal(proc, "is not the start this run began from")
    shutil.rmtree(run / "start")
    one_line_refusal(run_main("train", "--resume", str(run), "--restart", "--quiet"), "start: missing")


@pytest.mark.parametrize(
    "extra",
    [["--maze", "no-such-maze.yaml"], ["--mazes", "random:5x5:count=zero"], ["--mazes", "no-such-folder"]],
    ids=["maze", "spec", "folder"],
)
def test_a_refused_test_makes_no_out_and_no_lock(extra, tmp_path, source):
    for target in ("astar-static", str(source)):
        out = tmp_path / "out"
        proc = run_main("test", target, "--episodes", "1", "--out", str(out), *extra)
        assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1, proc.stderr
        assert not out.exists()


def test_an_empty_mazes_spec_is_refused(tmp_path, source):
    proc = run_main("test", str(source), "--episodes", "1", "--mazes", "", "--out", str(tmp_path / "o"))
    one_line_refusal(proc, "--mazes is empty")
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize(
    "pair",
    [("--episodes", "3", "episodes=abc"), ("--algo", "ddqn", "algo=foo"), ("--obs", "local", "obs=foo")],
)
def test_a_setting_given_twice_is_refused_even_when_the_set_value_is_bad(pair, tmp_path):
    flag, value, setting = pair
    proc = train(tmp_path / "out", flag, value, "--set", setting)
    one_line_refusal(proc, f"{flag} {value} and --set {setting}")
    assert not (tmp_path / "out").exists()


def test_an_empty_only_is_refused_before_the_study_folder_is_made(tmp_path):
    out = tmp_path / "study"
    proc = run_main("experiment", str(tiny_study(tmp_path)), "--out", str(out), "--only", "", "--quiet")
    one_line_refusal(proc, "names no algorithm", "ddqna")
    assert not out.exists()


def test_a_full_disk_in_a_study_job_advises_the_study_not_a_scratch_run():
    from agents.runs.hooks import keep_trained_state

    full = OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), "s/jobs/job-0/run/model.pt")
    study = keep_trained_state(full, lambda: None, Path("s/jobs/job-0/checkpoint"), Path("s/jobs/job-0/run"))
    assert "run the same command again" in study.strerror and "--resume" not in study.strerror
    alone = keep_trained_state(full, lambda: None, Path("r/checkpoint"), Path("r"))
    assert "python main.py train --resume r" in alone.strerror
