"""Atomic writes everywhere.

``infra.fileio`` writes to a temporary name in the destination folder, fsyncs and renames.
These tests interrupt writers between the write and the rename — an exception from
``os.replace``, Ctrl+C inside the writer, and a real ``SIGKILL`` of a process that is
writing — and check that the old file is intact and (when the process survives) that no
temporary file is left behind. An audit then reads the source of ``sim/``, ``agents/`` and
``app/`` and fails when any file writer bypasses the helper.
"""

from __future__ import annotations

import ast
import os
import signal
import stat
import subprocess
import sys
import time
from pathlib import Path

import pytest
import torch

import infra.fileio
from infra.fileio import atomic_write_bytes, atomic_write_text, atomic_write_with

from conftest import ROOT

OLD = b"old contents\n" * 100


class SimulatedCrash(OSError):
    """What the patched ``os.replace`` raises: the process 'died' after writing, before renaming."""


@pytest.fixture
def no_rename(monkeypatch):
    """Every atomic write fails between its write and its rename."""
    calls = []

    def replace(src, dst):
        calls.append((src, dst))
        assert Path(src).is_file() and Path(src).stat().st_size > 0  # the new contents were written
        raise SimulatedCrash("simulated crash before the rename")

    monkeypatch.setattr(infra.fileio.os, "replace", replace)
    return calls


def _writers(tmp_path: Path):
    """(name, target file, write()) for the helper and for real writers of the project."""
    from agents.learning.config import AgentConfig
    from agents.runs.evaluate import write_test_json
    from agents.runs.folder import write_json, write_run_yaml
    from agents.study.report import write_report
    from agents.study.results import write_results_csv
    from infra.tensorfile import save_weights
    from sim.maze import Maze

    maze = Maze.from_text('format: ddqna-maze/1\nname: m\ngrid: ["S..", ".#.", "..G"]\n')
    return [
        ("atomic_write_text", tmp_path / "a.txt", lambda p: atomic_write_text(p, "new text")),
        ("atomic_write_bytes", tmp_path / "b.bin", lambda p: atomic_write_bytes(p, b"\x00new")),
        (
            "atomic_write_with + torch.save",
            tmp_path / "w.pt",
            lambda p: atomic_write_with(p, lambda tmp: torch.save({"x": torch.ones(3)}, tmp)),
        ),
        ("Maze.save", tmp_path / "maze.yaml", lambda p: maze.save(p)),
        (
            "save_weights (model.pt)",
            tmp_path / "model.pt",
            lambda p: save_weights(p, {"w": torch.zeros(2, 2)}),
        ),
        ("write_json (train.json)", tmp_path / "train.json", lambda p: write_json(p, {"episodes": 3})),
        (
            "write_run_yaml (run.yaml)",
            tmp_path / "run.yaml",
            lambda p: write_run_yaml(p.parent, maze=maze, config=AgentConfig(), seed=0),
        ),
        (
            "write_test_json (test.json)",
            tmp_path / "test.json",
            lambda p: write_test_json(p.parent, {"algo": "x", "goal_rate": 1.0}),
        ),
        ("write_results_csv (results.csv)", tmp_path / "results.csv", lambda p: write_results_csv(p, [])),
        ("write_report (report.md)", tmp_path / "report.md", lambda p: write_report(p, "# new report\n")),
    ]


@pytest.mark.parametrize("index", range(10))
def test_a_writer_interrupted_before_the_rename_leaves_the_old_file(tmp_path, no_rename, index):
    name, target, write = _writers(tmp_path)[index]
    target.write_bytes(OLD)
    before = sorted(p.name for p in tmp_path.iterdir())
    with pytest.raises(SimulatedCrash):
        write(target)
    assert no_rename, f"{name} did not go through infra.fileio"
    assert target.read_bytes() == OLD, f"{name} damaged the old file"
    assert sorted(p.name for p in tmp_path.iterdir()) == before, f"{name} left a temporary file behind"


def test_writer_list_is_complete(tmp_path):
    assert len(_writers(tmp_path)) == 10  # keep the parametrize range in step


@pytest.mark.parametrize("exc", [KeyboardInterrupt, RuntimeError, MemoryError])
def test_failure_inside_the_writer_keeps_the_old_file_and_no_temp(tmp_path, exc):
    """Ctrl+C (or any error) half-way through writing the temporary file."""
    target = tmp_path / "model.pt"
    target.write_bytes(OLD)

    def write(tmp: str) -> None:
        with open(tmp, "wb") as handle:
            handle.write(b"half a file")
        raise exc("interrupted")

    with pytest.raises(exc):
        atomic_write_with(target, write)
    assert target.read_bytes() == OLD
    assert [p.name for p in tmp_path.iterdir()] == ["model.pt"]


def test_no_old_file_means_no_file_after_a_crash(tmp_path, no_rename):
    with pytest.raises(SimulatedCrash):
        atomic_write_text(tmp_path / "new.yaml", "x: 1\n")
    assert list(tmp_path.iterdir()) == []


_PAUSED_WRITER = """
import os, sys, time
sys.path.insert(0, {root!r})
import infra.fileio
real = os.replace
def paused_replace(src, dst):
    print("READY " + src, flush=True)
    time.sleep(60)  # the parent SIGKILLs us here: written, fsynced, not renamed
    real(src, dst)
infra.fileio.os.replace = paused_replace
infra.fileio.atomic_write_bytes({target!r}, b"new contents " * 100000)
"""


def test_sigkill_between_write_and_rename(tmp_path):
    """A real process killed after the write and before the rename: the old file is intact."""
    target = tmp_path / "metrics.csv"
    target.write_bytes(OLD)
    proc = subprocess.Popen(
        [sys.executable, "-c", _PAUSED_WRITER.format(root=str(ROOT), target=str(target))],
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        line = proc.stdout.readline()
        assert line.startswith("READY "), line
        tmp = Path(line.split(" ", 1)[1].strip())
        assert tmp.parent == tmp_path and tmp.stat().st_size == len(b"new contents ") * 100000
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
    finally:
        proc.kill()
        proc.stdout.close()
    assert proc.returncode == -signal.SIGKILL
    assert target.read_bytes() == OLD
    # A killed process cannot clean up: its hidden temporary (".metrics.csv.*.tmp") stays, and
    # the next write neither reads nor trips over it.
    assert [p.name for p in tmp_path.iterdir() if p != target] == [tmp.name]
    atomic_write_bytes(target, b"next")
    assert target.read_bytes() == b"next"


_LOOPING_WRITER = """
import sys
sys.path.insert(0, {root!r})
from infra.fileio import atomic_write_bytes
big = {{b"A": b"A" * 3_000_000, b"B": b"B" * 3_000_000}}
print("go", flush=True)
i = 0
while True:
    atomic_write_bytes({target!r}, big[b"AB"[i % 2:i % 2 + 1]])
    i += 1
"""


def test_sigkill_at_random_moments_never_leaves_a_partial_file(tmp_path):
    """Kill a process that rewrites a 3 MB file in a loop, at several moments: always all A or all B."""
    target = tmp_path / "model.pt"
    target.write_bytes(b"A" * 3_000_000)
    for delay in (0.05, 0.13, 0.21, 0.34, 0.55):
        proc = subprocess.Popen(
            [sys.executable, "-c", _LOOPING_WRITER.format(root=str(ROOT), target=str(target))],
            stdout=subprocess.PIPE,
            text=True,
        )
        assert proc.stdout.readline().strip() == "go"
        time.sleep(delay)
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
        proc.stdout.close()
        data = target.read_bytes()
        assert data in (b"A" * 3_000_000, b"B" * 3_000_000), (
            f"partial file after SIGKILL at {delay} s ({len(data)} bytes)"
        )


def test_permissions_are_those_of_an_ordinary_write(tmp_path):
    """mkstemp makes 0600 files; the helper gives a new file 0666 minus the umask and keeps a replaced file's mode."""
    umask = os.umask(0o022)
    os.umask(umask)
    atomic_write_text(tmp_path / "new.yaml", "x\n")
    assert stat.S_IMODE((tmp_path / "new.yaml").stat().st_mode) == 0o666 & ~umask
    kept = tmp_path / "kept.yaml"
    kept.write_text("old\n")
    os.chmod(kept, 0o640)
    atomic_write_text(kept, "new\n")
    assert stat.S_IMODE(kept.stat().st_mode) == 0o640 and kept.read_text() == "new\n"


def test_suffix_lets_pygame_choose_png(tmp_path):
    """pygame.image.save picks the format by the name: the temporary name ends with the suffix."""
    os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
    import pygame

    seen = []
    surface = pygame.Surface((4, 3))

    def write(tmp: str) -> None:
        seen.append(tmp)
        pygame.image.save(surface, tmp)

    atomic_write_with(tmp_path / "shot.png", write, suffix=".tmp.png")
    assert seen[0].endswith(".tmp.png")
    assert (tmp_path / "shot.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


# ---------------------------------------------------------------------------- the audit

#: Writer calls by name: (module or object, attribute). ``None`` matches any object.
WRITER_CALLS = {
    ("torch", "save"),
    ("np", "save"),
    ("np", "savez"),
    ("np", "savez_compressed"),
    ("np", "savetxt"),
    ("numpy", "save"),
    ("numpy", "savez"),
    ("numpy", "savetxt"),
    ("pickle", "dump"),
    (None, "write_text"),
    (None, "write_bytes"),
    (None, "savefig"),
    (None, "to_csv"),
    ("image", "save"),  # pygame.image.save
    ("os", "replace"),
    ("os", "rename"),
    ("os", "link"),
    ("shutil", "move"),
    ("shutil", "copy"),
    ("shutil", "copyfile"),
    ("shutil", "copy2"),
    ("tempfile", "mkstemp"),
    ("tempfile", "NamedTemporaryFile"),
}
#: The helpers that hand a writer a temporary path (or an open temporary file).
ATOMIC_WRITERS = ("atomic_write_with", "atomic_write_stream")
#: Known exceptions, with the reason they are safe.
ALLOWED = {
    # Swaps whole folders whose files were each written by the helper (write_run, save_checkpoint).
    ("app/autosave.py", "rename"),
    # The folder lock's own file: it holds only the holder's PID and is never read as data.
    ("agents/runs/lock.py", "open"),
    # Encodes the PNG into memory (pygame truncates files silently on a full disk); the bytes
    # are then written with atomic_write_bytes.
    ("app/commands/screenshot.py", "save"),
}


def _dotted(node: ast.AST) -> tuple[str | None, str | None]:
    """``torch.save`` -> ('torch', 'save'); ``pygame.image.save`` -> ('image', 'save'); ``open`` -> (None, 'open')."""
    if isinstance(node, ast.Attribute):
        base = node.value
        owner = (
            base.attr if isinstance(base, ast.Attribute) else base.id if isinstance(base, ast.Name) else None
        )
        return owner, node.attr
    if isinstance(node, ast.Name):
        return None, node.id
    return None, None


def _open_mode(call: ast.Call, owner: str | None) -> str | None:
    """The mode of an ``open`` call (``'r'`` by default), or ``'?'`` when it is not a literal."""
    positional = (
        1 if owner in (None, "io", "os") else 0
    )  # open(file, mode) / io.open / os.fdopen; Path.open(mode)
    mode: ast.AST | None = call.args[positional] if len(call.args) > positional else None
    for keyword in call.keywords:
        if keyword.arg == "mode":
            mode = keyword.value
    if mode is None:
        return "r"
    return mode.value if isinstance(mode, ast.Constant) and isinstance(mode.value, str) else "?"


def _is_writer(call: ast.Call) -> str | None:
    """A description when ``call`` writes or renames a file, else ``None``."""
    owner, name = _dotted(call.func)
    if name in ("open", "fdopen"):
        mode = _open_mode(call, owner)
        return f"open(..., {mode!r})" if any(c in mode for c in "wax+?") else None
    if owner == "os" and name == "open":
        return "os.open"
    if (owner, name) in WRITER_CALLS or (None, name) in WRITER_CALLS:
        return f"{owner + '.' if owner else ''}{name}(...)"
    if isinstance(call.func, ast.Attribute) and name == "rename":
        return ".rename(...)"
    if (
        isinstance(call.func, ast.Attribute)
        and name == "replace"
        and owner != "dataclasses"
        and len(call.args) == 1
        and not call.keywords
    ):
        return ".replace(...)"  # Path.replace(target); str.replace takes two arguments
    return None


def audit_source(source: str, filename: str = "<src>") -> list[str]:
    """Writer calls in ``source`` that do not go through ``infra.fileio.atomic_write_with``.

    A writer is accepted only inside a function handed to ``atomic_write_with`` (a lambda in
    the call, or a nested ``def`` whose name is passed to it) and writing to that function's
    parameter — the temporary path.
    """
    tree = ast.parse(source, filename)
    parents: dict[ast.AST, ast.AST] = {}
    for node in ast.walk(tree):
        for child in ast.iter_child_nodes(node):
            parents[child] = node
    handed: set[str] = set()  # names of functions passed to atomic_write_with
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and _dotted(node.func)[1] in ATOMIC_WRITERS:
            for arg in node.args[1:2] + [k.value for k in node.keywords if k.arg == "write"]:
                if isinstance(arg, ast.Name):
                    handed.add(arg.id)

    def inside_atomic_writer(call: ast.Call) -> bool:
        node: ast.AST | None = call
        while node is not None:
            parent = parents.get(node)
            function = None
            if (
                isinstance(node, ast.Lambda)
                and isinstance(parent, ast.Call)
                and _dotted(parent.func)[1] in ATOMIC_WRITERS
            ):
                function = node
            elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and node.name in handed:
                function = node
            if function is not None:
                params = {a.arg for a in function.args.args}
                names = {n.id for arg in call.args for n in ast.walk(arg) if isinstance(n, ast.Name)}
                return bool(params & names)
            node = parent
        return False

    problems = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Call):
            what = _is_writer(node)
            if what and not inside_atomic_writer(node) and (filename, _dotted(node.func)[1]) not in ALLOWED:
                problems.append(f"{filename}:{node.lineno}: {what} bypasses infra.fileio")
    return problems


def _source_files() -> list[Path]:
    files = []
    for folder in ("sim", "agents", "app"):
        files += sorted((ROOT / folder).rglob("*.py"))
    return [f for f in files if f.relative_to(ROOT).as_posix() != "infra/fileio.py"]


def test_audit_finds_planted_writers():
    """The audit itself: it flags direct writes and accepts the helper's idioms."""
    bad = [
        'open(p, "w").write("x")',
        'open(p, mode="wb")',
        'path.open("a")',
        'Path(p).write_text("x")',
        "p.write_bytes(b)",
        "torch.save(w, p)",
        "np.save(p, a)",
        'fig.savefig("x.png")',
        "pygame.image.save(s, p)",
        "os.replace(a, b)",
        "tmp.rename(out)",
        "tempfile.mkstemp()",
        "shutil.copy(a, b)",
        "open(p, m)",
        "atomic_write_with(p, lambda tmp: torch.save(w, other))",  # writes beside the temporary path
    ]
    for line in bad:
        assert audit_source(line), line
    good = [
        "open(p).read()",
        'open(p, "rb")',
        'path.open(encoding="utf-8")',
        "atomic_write_text(p, t)",
        "atomic_write_with(p, lambda tmp: torch.save(w, tmp))",
        "atomic_write_stream(p, lambda handle: torch.save(w, handle))",
        'atomic_write_with(p, lambda tmp: fig.savefig(tmp, format="png"))',
        "def f():\n    def write(tmp):\n        with open(tmp, 'wb') as h:\n            h.write(b)\n    atomic_write_with(p, write)",
        'text.replace("a", "b")',
        "torch.load(p, weights_only=True)",
    ]
    for line in good:
        assert not audit_source(line), line


def test_every_writer_goes_through_sim_fileio():
    problems = []
    for path in _source_files():
        problems += audit_source(path.read_text(encoding="utf-8"), path.relative_to(ROOT).as_posix())
    assert not problems, "write through infra.fileio (atomic_write_text / _bytes / _with):\n" + "\n".join(
        problems
    )
    assert len(_source_files()) > 30  # the audit did read the tree
