"""The sim commands as a user runs them: ``python main.py generate ...`` and ``plan MAZE``."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest
from inprocess import run_main
from test_maze import BAD_FILES

from sim.astar import astar, path_cost, shortest_path
from sim.generate import generate_maze
from sim.maze import Maze

ROOT = Path(__file__).resolve().parent.parent
PAPER = ROOT / "saves" / "mazes" / "paper"


def main(*args: str) -> subprocess.CompletedProcess:
    """``python main.py ARGS`` from the project root, in this process (``tests/inprocess.py``)."""
    return run_main(*map(str, args), cwd=ROOT)


def assert_one_line_error(proc: subprocess.CompletedProcess, *fragments: str) -> None:
    assert proc.returncode == 2, (proc.returncode, proc.stderr)
    assert "Traceback" not in proc.stderr
    assert len(proc.stderr.splitlines()) == 1, proc.stderr
    assert proc.stdout == ""
    for fragment in fragments:
        assert fragment in proc.stderr, (fragment, proc.stderr)


# ---------------------------------------------------------------------------- generate
def test_generate_writes_the_generated_maze(tmp_path):
    out = tmp_path / "made.yaml"
    proc = main(
        "generate", "--rows", 12, "--cols", 14, "--dynamic", 2, "--density", 0.2, "--seed", 5, "--out", out
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == "" and f"wrote {out}" in proc.stdout and "12x14" in proc.stdout
    maze = Maze.load(out)
    assert maze == generate_maze(12, 14, density=0.2, n_dynamic=2, seed=5, name="made")
    # the same command again writes the same bytes
    again = tmp_path / "again" / "made.yaml"
    assert (
        main(
            "generate",
            "--rows",
            12,
            "--cols",
            14,
            "--dynamic",
            2,
            "--density",
            0.2,
            "--seed",
            5,
            "--out",
            again,
        ).returncode
        == 0
    )
    assert again.read_bytes() == out.read_bytes()


def test_generate_defaults_placement_and_name(tmp_path):
    out = tmp_path / "d.yaml"
    assert main("generate", "--out", out).returncode == 0
    assert Maze.load(out) == generate_maze(10, 10, n_dynamic=1, seed=0, name="d")
    out = tmp_path / "p.yaml"
    assert (
        main("generate", "--placement", "on_path", "--name", "hard one", "--seed", 3, "--out", out).returncode
        == 0
    )
    maze = Maze.load(out)
    assert maze.name == "hard one" and maze == generate_maze(
        10, 10, seed=3, placement="on_path", name="hard one"
    )
    assert maze.obstacles[0].cell in astar(maze.walls, maze.start, maze.goal)


@pytest.mark.parametrize(
    "args, fragment",
    [
        (["--rows", 2], "between 3 and 64"),
        (["--cols", 65], "between 3 and 64"),
        (["--density", 1.5], "density"),
        (["--dynamic", -1], "n_dynamic"),
        (["--rows", 3, "--cols", 3, "--dynamic", 20], "attempts"),
    ],
)
def test_generate_bad_input(tmp_path, args, fragment):
    proc = main("generate", *args, "--out", tmp_path / "x.yaml")
    assert_one_line_error(proc, fragment)
    assert not (tmp_path / "x.yaml").exists()


def test_generate_unwritable_output(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    assert_one_line_error(main("generate", "--out", blocker / "x.yaml"), "cannot write")


# ---------------------------------------------------------------------------- plan
@pytest.mark.parametrize("name", ["env-01", "env-11-k3"])
def test_plan_prints_the_astar_path_and_cost(name):
    path_file = PAPER / f"{name}.yaml"
    proc = main("plan", path_file)
    assert proc.returncode == 0 and proc.stderr == "", proc.stderr
    maze = Maze.load(path_file)
    path = shortest_path(maze.walls, maze.start, maze.goal)  # the path the app draws
    lines = proc.stdout.splitlines()
    assert lines[0].startswith(f"maze {name}: {maze.rows}x{maze.cols}")
    printed = [tuple(map(int, m)) for m in re.findall(r"\((\d+),(\d+)\)", lines[1])]
    assert lines[1].startswith("path: ") and printed == path
    assert lines[2] == f"steps: {len(path) - 1}"
    assert lines[3] == f"cost: {path_cost(path):.4f}"
    grid = lines[4:]
    assert len(grid) == maze.rows and all(len(row) == maze.cols for row in grid)
    stars = {(r, c) for r, row in enumerate(grid) for c, ch in enumerate(row) if ch == "*"}
    assert stars == set(path[1:-1]) - {o.cell for o in maze.obstacles}
    assert grid[maze.start[0]][maze.start[1]] == "S" and grid[maze.goal[0]][maze.goal[1]] == "G"


def test_plan_accepts_crlf_and_bom(tmp_path):
    text = (PAPER / "env-01.yaml").read_bytes().replace(b"\n", b"\r\n")
    (tmp_path / "win.yaml").write_bytes(b"\xef\xbb\xbf" + text)
    proc = main("plan", tmp_path / "win.yaml")
    assert proc.returncode == 0 and proc.stdout == main("plan", PAPER / "env-01.yaml").stdout


@pytest.fixture(scope="module")
def bad_runs(tmp_path_factory) -> dict[str, tuple[Path, subprocess.CompletedProcess]]:
    """``plan`` on every bad maze file of test_maze."""
    folder = tmp_path_factory.mktemp("bad")
    files = {}
    for case, (content, _) in BAD_FILES.items():
        files[case] = folder / f"{case}.yaml"
        files[case].write_bytes(content)
    files["missing_file"] = folder / "does-not-exist.yaml"
    files["a_folder"] = folder
    return {case: (path, main("plan", path)) for case, path in files.items()}


@pytest.mark.parametrize("case", sorted(BAD_FILES) + ["missing_file", "a_folder"])
def test_plan_bad_file_one_line_exit_2(bad_runs, case):
    path, proc = bad_runs[case]
    fragments = BAD_FILES[case][1] if case in BAD_FILES else ()
    assert_one_line_error(proc, str(path), *fragments)
