"""Nothing is written where it should not be: file names built from user data (maze names,
grid values) go through one rule (``infra.names.safe_component``), every file of a study stays
under ``--out``, ``--out ""`` is refused, and ``generate`` replaces only maze files without
``--force``.
"""

from __future__ import annotations

import contextlib
import io
import os
import subprocess
import warnings
from pathlib import Path

import pytest
import yaml
from inprocess import run_main

import main as entry
from agents.errors import AgentError
from agents.study.config import load_study
from agents.study.plan import RUN_NAME_LIMIT, expand, run_folder_name
from agents.study.report import figure_path
from infra.names import MAX_COMPONENT, MAX_LABEL, label, printable, safe_component

from conftest import ROOT

HOSTILE = {
    "dotdot": "x/" + "../" * 12 + "ESCAPED/owned",
    "long": "n" * 5000,
    "nul": "a\0b",
    "newline": "two\nlines",
    "escape": "\x1b[2J\x1b[31mred",
}
ENV01 = ROOT / "saves" / "mazes" / "paper" / "env-01.yaml"


def run_cli(*args: str) -> subprocess.CompletedProcess:
    """``run_main``, with argparse's ``SystemExit`` (a refused argument) as the exit code."""
    out, err = io.StringIO(), io.StringIO()
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code = entry.main(list(args))
    except SystemExit as exc:
        code = exc.code
    return subprocess.CompletedProcess(args, code, out.getvalue(), err.getvalue())


def assert_one_safe_component(name: str, limit: int = MAX_COMPONENT) -> None:
    assert name and len(name) <= limit and name.isprintable() and name.isascii(), name
    assert "/" not in name and "\\" not in name and "\0" not in name and not name.startswith("."), name
    assert Path(name).name == name and name not in (".", "..")


@pytest.mark.parametrize("key", list(HOSTILE))
def test_every_hostile_name_becomes_one_bounded_component(key):
    assert_one_safe_component(safe_component(HOSTILE[key]))
    folder = run_folder_name(HOSTILE[key], "ddqna", {"blocked_move": HOSTILE[key]}, 0)
    assert_one_safe_component(folder, RUN_NAME_LIMIT)
    plots = Path("/study/plots")
    assert figure_path(plots, "learning", HOSTILE[key]).parent == plots


def test_long_names_that_share_a_start_stay_apart_and_short_names_keep_their_look():
    assert safe_component("a" * 300 + "1") != safe_component("a" * 300 + "2")
    assert (
        safe_component("env-01") == "env-01"
        and run_folder_name("env 1", "ddqna", {}, 0) == "env_1__ddqna__s0"
    )
    assert run_folder_name("env-01", "ddqna", {"guidance_p": 0.25}, 2) == "env-01__ddqna__p=0.25__s2"


def test_two_names_that_clean_to_one_get_two_figures():
    taken: set[Path] = set()
    first, second = (figure_path(Path("plots"), "learning", n, taken) for n in ("a b", "a/b"))
    assert first != second and first.parent == second.parent == Path("plots")


def _files(folder: Path) -> set[Path]:
    return {p for p in folder.rglob("*") if p.is_file()}


def test_a_study_of_hostile_maze_names_writes_only_under_out(tmp_path):
    """The red team's F6 and F10: one study whose maze names climb out of plots/, run past the
    file system's name limit, or hold a NUL, a newline and an escape sequence."""
    grid = yaml.safe_load(ENV01.read_text())["grid"]
    mazes = []
    for key, name in HOSTILE.items():
        path = tmp_path / "mazes" / f"{key}.yaml"
        path.parent.mkdir(exist_ok=True)
        path.write_text(yaml.safe_dump({"format": "ddqna-maze/1", "name": name, "grid": grid}))
        mazes.append(str(path))
    config = tmp_path / "study.yaml"
    config.write_text(
        yaml.safe_dump(
            {
                "format": "ddqna-experiment/1",
                "name": "evil \x1b[31m study\n",
                "mazes": mazes,
                "algos": ["ddqna"],
                "seeds": 1,
                "episodes": 2,
                "test_episodes": 1,
                "settings": {"hidden": 16, "batch_size": 16, "learning_starts": 16, "max_steps": 30},
            }
        )
    )
    before = _files(tmp_path)
    out = tmp_path / "deep" / "study"
    with warnings.catch_warnings(record=True) as warned:
        warnings.simplefilter("always")
        proc = run_main(
            "--no-display", "experiment", str(config), "--out", str(out), "--workers", "1", "--quiet"
        )
    assert proc.returncode == 0, proc.stderr
    # the figures show the names cut short and escaped: a 5000-character name made matplotlib
    # warn that it could not lay the figure out, a NUL that a glyph was missing (raw, on stderr)
    assert not [str(w.message) for w in warned if "Glyph" in str(w.message) or "layout" in str(w.message)]
    written = _files(tmp_path) - before
    assert written and all(p.is_relative_to(out) for p in written), sorted(map(str, written))
    assert not (tmp_path / "ESCAPED").exists() and not Path("/ESCAPED").exists()
    learning = sorted(p.name for p in (out / "plots").glob("learning-*.png"))
    assert len(learning) == len(HOSTILE), learning
    assert len(list((out / "runs").iterdir())) == len(HOSTILE)
    assert "\x1b" not in proc.stdout + proc.stderr
    assert all(line.isprintable() for line in (proc.stdout + proc.stderr).splitlines())
    # report.md quotes the names escaped, one table row a line: ``cat report.md`` ran the escapes
    report = (out / "report.md").read_text(encoding="utf-8").splitlines()
    assert all(line.isprintable() for line in report), [line for line in report if not line.isprintable()]
    assert all(line.endswith("|") for line in report if line.startswith("|"))


def test_an_empty_out_is_refused_with_one_line(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    config = ROOT / "assets" / "experiments" / "smoke.yaml"
    for argv in (
        ["experiment", str(config), "--out", ""],
        ["experiment", str(config), "--out", "  "],
        ["generate", "--out", ""],
        ["train", str(ENV01), "--out", ""],
    ):
        proc = run_cli(*argv)
        lines = [line for line in proc.stderr.splitlines() if line.strip()]
        assert proc.returncode == 2 and len(lines) == 1 and "empty" in lines[0], (argv, proc.stderr)
    assert list(tmp_path.iterdir()) == []


def test_generate_replaces_no_file_without_force_and_never_a_link(tmp_path):
    precious = tmp_path / "passwd"
    precious.write_text("root:x:0:0:root:/root:/bin/bash\n")
    proc = run_main("generate", "--out", str(precious))
    assert proc.returncode == 2 and "--force" in proc.stderr and len(proc.stderr.splitlines()) == 1
    assert precious.read_text().startswith("root:x:0:0")
    maze = tmp_path / "maze.yaml"
    assert run_main("generate", "--out", str(maze), "--seed", "1").returncode == 0
    # a file that starts like a maze may hold more (notes, another maze): it was replaced
    notes = maze.read_text() + "# my notes on this maze\n"
    maze.write_text(notes)
    proc = run_main("generate", "--out", str(maze), "--seed", "2")
    assert proc.returncode == 2 and "already exists" in proc.stderr and len(proc.stderr.splitlines()) == 1
    assert maze.read_text() == notes
    assert run_main("generate", "--out", str(maze), "--seed", "2", "--force").returncode == 0
    assert maze.read_text() != notes
    assert run_main("generate", "--out", str(tmp_path)).returncode == 2  # a folder: never
    assert run_main("generate", "--out", str(precious), "--force").returncode == 0
    assert "format: ddqna-maze/1" in precious.read_text()
    target = tmp_path / "target.yaml"
    target.write_text("format: ddqna-maze/1\n# the rest of it\n")
    link = tmp_path / "link.yaml"
    link.symlink_to(target)
    for force in ([], ["--force"]):  # a link: never, not even forced
        proc = run_main("generate", "--out", str(link), *force)
        assert proc.returncode == 2 and "is a link" in proc.stderr and len(proc.stderr.splitlines()) == 1
    assert link.is_symlink() and target.read_text() == "format: ddqna-maze/1\n# the rest of it\n"
    dangling = tmp_path / "dangling.yaml"
    dangling.symlink_to(tmp_path / "nowhere.yaml")
    assert run_main("generate", "--out", str(dangling)).returncode == 2
    assert not (tmp_path / "nowhere.yaml").exists()


def test_printable_shows_control_characters_as_escapes():
    assert printable("a\x1bb\nc\0") == "a\\x1bb\\nc\\x00" and printable("é") == "é"
    assert os.sep not in safe_component("/etc/passwd") and safe_component("") == "maze"


@pytest.mark.parametrize("key", list(HOSTILE))
def test_a_name_in_a_figure_is_escaped_and_short(key):
    shown = label(HOSTILE[key])
    assert len(shown) <= MAX_LABEL and shown.isprintable(), shown
    assert label("env-01") == "env-01" and label("n" * 100).endswith("…")


def test_two_mazes_whose_names_make_one_folder_name_are_refused_naming_the_mazes(tmp_path):
    """``a b`` and ``a/b`` make one run folder: the refusal blamed the algorithm's variants."""
    grid = yaml.safe_load(ENV01.read_text())["grid"]
    mazes = []
    for i, name in enumerate(("a b", "a/b")):
        path = tmp_path / f"m{i}.yaml"
        path.write_text(yaml.safe_dump({"format": "ddqna-maze/1", "name": name, "grid": grid}))
        mazes.append(str(path))
    config = tmp_path / "study.yaml"
    config.write_text(
        yaml.safe_dump(
            {"format": "ddqna-experiment/1", "name": "clash", "mazes": mazes, "algos": ["ddqna"], "seeds": 1}
        )
    )
    with pytest.raises(AgentError, match=r"mazes: the mazes named 'a b', 'a/b' make one run folder name"):
        expand(load_study(config), tmp_path / "out")
