"""Fuzzed loaders (issue 7 item 3): random bytes, random YAML and mutated valid files.

Every loader a user can hand a file to — ``Maze.from_text`` / ``Maze.load``,
``read_run_yaml`` / ``load_run``, ``load_checkpoint`` and the study loader ``load_study`` —
either loads it or raises the project's own error (``MazeError`` / ``AgentError``) with a
non-empty, one-line message: never another exception type, never a hang (each call runs
under a ``SIGALRM`` limit far above any real load time, so only a hang trips it). The same holds
for the commands given such files (``plan``, ``test astar-static``, ``test DIR``): exit 0,
or exit 2 with exactly one stderr line and no traceback.

Everything is seeded (``derandomize=True`` and a fixed ``random.Random``), so a failure
reproduces. The example counts scale with the Hypothesis profile (``tests/conftest.py``):
50 and 12 by default, 200 and 50 under ``CI=true``.
"""

from __future__ import annotations

import contextlib
import random
import shutil
import signal
from pathlib import Path
from typing import Any, Callable

import pytest
import torch
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_cli_agents import assert_one_line_error, main_py

from agents.errors import AgentError
from agents.learning.checkpoint import load_checkpoint
from agents.learning.config import AgentConfig
from agents.learning.trainer import Trainer
from agents.runs.folder import load_run, read_run_yaml
from agents.study.config import load_study
from sim.maze import FORMAT, MOTIONS, Maze, MazeError

from conftest import ROOT

PAPER = ROOT / "saves" / "mazes" / "paper"
MAZE_FILES = sorted(PAPER.glob("*.yaml"))
MAZE_BYTES = [p.read_bytes() for p in MAZE_FILES]
STUDY_FILES = sorted((ROOT / "assets" / "experiments").glob("*.yaml"))
STUDY_BYTES = [p.read_bytes() for p in STUDY_FILES]
ENV01 = str(PAPER / "env-01.yaml")

#: A loader call still running after this long hangs (SIGALRM); a real one takes milliseconds.
CALL_SECONDS = 10.0
#: twice the profile's example count (the loaders are cheap); a quarter of that for the slow one
EXAMPLES = 2 * settings.default.max_examples
FUZZ = settings(
    derandomize=True,
    database=None,
    max_examples=EXAMPLES,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
FUZZ_SLOWER = settings(FUZZ, max_examples=max(10, EXAMPLES // 4))


class Hang(BaseException):
    """Raised by SIGALRM inside a loader; a BaseException so no ``except Exception`` swallows it."""


@contextlib.contextmanager
def time_limit(seconds: float):
    """Fail the call (AssertionError) when it runs longer than ``seconds``."""

    def on_alarm(signum, frame):
        raise Hang()

    previous = signal.signal(signal.SIGALRM, on_alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    except Hang:
        raise AssertionError(f"the loader hung: still running after {seconds} s") from None
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def command(*args: str):
    """``main.py ARGS`` in this process under the hang limit of a command (a minute)."""
    with time_limit(6 * CALL_SECONDS):
        return main_py(*args)


def loads_or_refuses(load: Callable[[], Any], error: type[Exception]) -> Any:
    """Run ``load()``: its result, or ``None`` when it raised ``error`` with a one-line message.

    Any other exception propagates and fails the test.
    """
    with time_limit(CALL_SECONDS):
        try:
            return load()
        except error as exc:
            message = str(exc)
            assert message.strip(), f"{type(exc).__name__} with an empty message"
            assert "\n" not in message, f"the message is not one line: {message!r}"
            return None


# ---------------------------------------------------------------------------- strategies

#: Snippets a mutation inserts: YAML syntax, tags, anchors, odd numbers, control bytes.
TOKENS = [
    b"&a ",
    b"*a",
    b"&a [*a, *a]",
    b"!!python/object/apply:os.system ['true']",
    b"!!binary ",
    b"!!int ",
    b"!!float ",
    b"!!bool ",
    b"!!timestamp ",
    b"!!null ",
    b"!!str ",
    b"!!seq ",
    b"!!map ",
    b"[",
    b"]",
    b"{",
    b"}",
    b": ",
    b"- ",
    b"? ",
    b"<<: ",
    b"\t",
    b"\r",
    b'"',
    b"'",
    b"#",
    b"|",
    b">",
    b"%YAML 1.1\n",
    b"---\n",
    b"...\n",
    b"~",
    b"null",
    b"true",
    b".nan",
    b".inf",
    b"-.inf",
    b"1e400",
    b"-1",
    b"0",
    b"65",
    b"2000000",
    b"99999999999999999999",
    b"1" * 4400,
    b"0x" + b"f" * 40,
    b"2024-13-45",
    b"12:30:61",
    b"\xff\xfe",
    b"\xc3",
    b"\x00",
    b"\x85",
    b"\xe2\x80\xa8",
    b"S",
    b"G",
    b"O",
    b"#",
    b".",
    b"patrol",
    b"static",
    b"waypoints: [[0, 0]]",
]
NUMBERS = [
    b"0",
    b"-1",
    b"1",
    b"2",
    b"3",
    b"63",
    b"64",
    b"65",
    b"1000000",
    b"1000001",
    b"0.5",
    b"1e400",
    b"-0",
    b"007",
    b"99999999999999999999999",
    b"1" * 5000,
    b"[1, 2]",
    b"x",
]


def mutate(data: bytes, ops: list[tuple[int, float, int]]) -> bytes:  # noqa: C901 (one branch per mutation kind)
    """Apply mutation ``ops`` (kind, position in 0..1, payload) to ``data``.

    Kinds: flip a bit, insert a byte, delete bytes, insert a token, delete / duplicate /
    swap lines, truncate, change a number, change a grid cell.
    """
    out = bytearray(data)
    for kind, where, payload in ops:
        if not out:
            out = bytearray(b"\n")
        pos = min(int(where * len(out)), len(out) - 1)
        kind %= 10
        if kind == 0:
            out[pos] ^= 1 << (payload % 8)
        elif kind == 1:
            out.insert(pos, payload % 256)
        elif kind == 2:
            del out[pos : pos + 1 + payload % 16]
        elif kind == 3:
            out[pos:pos] = TOKENS[payload % len(TOKENS)]
        elif kind in (4, 5, 6):
            lines = bytes(out).split(b"\n")
            i = min(int(where * len(lines)), len(lines) - 1)
            if kind == 4:
                del lines[i]
            elif kind == 5:
                lines.insert(i, lines[payload % len(lines)])
            elif i + 1 < len(lines):
                lines[i], lines[i + 1] = lines[i + 1], lines[i]
            out = bytearray(b"\n".join(lines))
        elif kind == 7:
            del out[pos:]
        elif kind == 8:  # change the number at or after pos
            start = next((j for j in range(pos, len(out)) if chr(out[j]).isdigit()), None)
            if start is not None:
                end = start
                while end < len(out) and chr(out[end]).isdigit():
                    end += 1
                out[start:end] = NUMBERS[payload % len(NUMBERS)]
        else:  # change a grid character at or after pos
            j = next((j for j in range(pos, len(out)) if out[j] in b".#SGO"), None)
            if j is not None:
                out[j] = b".#SGOx "[payload % 7]
    return bytes(out)


def mutation_ops(max_ops: int = 4):
    return st.lists(
        st.tuples(st.integers(0, 9), st.floats(0, 1, allow_nan=False), st.integers(0, 10_000)),
        min_size=1,
        max_size=max_ops,
    )


def random_ops(rng: random.Random, max_ops: int = 3) -> list[tuple[int, float, int]]:
    """The same mutations from a plain seeded generator (for the subprocess tests)."""
    return [(rng.randrange(10), rng.random(), rng.randrange(10_000)) for _ in range(rng.randint(1, max_ops))]


_text = st.text(st.characters(exclude_categories=["Cs"]), max_size=12)
SCALARS = (
    st.none()
    | st.booleans()
    | st.integers()
    | st.integers(-3, 70)
    | st.floats(allow_nan=True, allow_infinity=True)
    | _text
    | st.sampled_from(
        [
            "S",
            "G",
            ".",
            "S.G",
            FORMAT,
            "ddqna-run/1",
            "ddqna-experiment/1",
            "ddqna",
            "ppo",
            "patrol",
            "static",
            "random_walk",
            "position",
            "local",
            "*",
            "saves/mazes/paper/*.yaml",
            "saves/mazes/paper/env-01.yaml",
            "/",
            "..",
            "\x00",
            "1" * 60,
        ]
    )
)
KEYS = (
    _text
    | st.integers(-2, 5)
    | st.sampled_from(
        [
            "format",
            "name",
            "seed",
            "grid",
            "dynamic_obstacles",
            "cell",
            "motion",
            "waypoints",
            "algo",
            "config",
            "maze",
            "mazes",
            "algos",
            "seeds",
            "episodes",
            "settings",
            "hidden",
            "max_steps",
            "p",
            "tables",
            "stack",
        ]
    )
)
YAML_VALUES = st.recursive(
    SCALARS,
    lambda inner: st.lists(inner, max_size=5) | st.dictionaries(KEYS, inner, max_size=5),
    max_leaves=25,
)
CELLS = st.lists(st.integers(-2, 12), min_size=0, max_size=3) | st.tuples(
    st.integers(-2, 12), st.integers(-2, 12)
).map(list)
GRID_ROWS = st.lists(st.text(st.sampled_from(".#SGO"), min_size=0, max_size=12), min_size=0, max_size=12)
MAZE_DOCS = st.fixed_dictionaries(
    {"format": st.just(FORMAT) | YAML_VALUES, "grid": GRID_ROWS | YAML_VALUES},
    optional={
        "name": _text | YAML_VALUES,
        "seed": st.integers() | YAML_VALUES,
        "dynamic_obstacles": st.lists(
            st.fixed_dictionaries(
                {"cell": CELLS | YAML_VALUES},
                optional={
                    "motion": st.sampled_from(MOTIONS) | YAML_VALUES,
                    "waypoints": st.lists(CELLS, max_size=3) | YAML_VALUES,
                },
            ),
            max_size=3,
        )
        | YAML_VALUES,
        "colour": YAML_VALUES,
    },
)


def dump(doc: Any) -> str:
    return yaml.safe_dump(doc, allow_unicode=True, sort_keys=False)


def leaf_paths(node: Any, path: tuple = ()) -> list[tuple]:
    """Every path into ``node`` (the root included)."""
    out = [path]
    if isinstance(node, dict):
        for key, value in node.items():
            out += leaf_paths(value, path + (key,))
    elif isinstance(node, list):
        for i, value in enumerate(node):
            out += leaf_paths(value, path + (i,))
    return out


def change_values(data: st.DataObject, doc: Any, max_changes: int = 3) -> Any:
    """Replace, delete or add values at random places of a parsed document (a copy)."""
    doc = yaml.safe_load(dump(doc))
    for _ in range(data.draw(st.integers(1, max_changes), label="changes")):
        paths = [p for p in leaf_paths(doc) if p]
        if not paths:
            break
        path = data.draw(st.sampled_from(paths), label="path")
        parent = doc
        for key in path[:-1]:
            parent = parent[key]
        action = data.draw(st.sampled_from(["replace", "replace", "delete", "add"]), label="action")
        if action == "delete" and isinstance(parent, dict):
            del parent[path[-1]]
        elif action == "add" and isinstance(parent, dict):
            parent[data.draw(KEYS, label="key")] = data.draw(YAML_VALUES, label="value")
        else:
            parent[path[-1]] = data.draw(YAML_VALUES | st.integers(-1, 70), label="value")
    return doc


# ---------------------------------------------------------------------------- fixtures


@pytest.fixture(scope="module")
def work(tmp_path_factory) -> Path:
    """A scratch folder for the files the fuzzers write."""
    return tmp_path_factory.mktemp("fuzz")


@pytest.fixture(scope="module")
def run_copy(trained_run, work) -> Callable[[], Path]:
    """``run_copy()``: a fresh copy of the trained run folder (its real model.pt included)."""

    def copy() -> Path:
        target = work / "run"
        shutil.rmtree(target, ignore_errors=True)
        shutil.copytree(trained_run, target)
        return target

    return copy


def _check_maze_bytes(path: Path, data: bytes) -> None:
    path.write_bytes(data)
    maze = loads_or_refuses(lambda: Maze.load(path), MazeError)
    if maze is not None:  # whatever loads saves and loads back the same
        assert Maze.from_text(maze.to_text(), default_name=maze.name) == maze


def _check_run(folder: Path) -> None:
    """``load_run`` (and building the run's policy) loads or raises AgentError; read_run_yaml agrees."""

    def load():
        run = load_run(folder)
        run.policy(run.maze)
        return run

    run = loads_or_refuses(load, AgentError)
    if run is not None:
        assert read_run_yaml(folder)[2] == run.seed
    else:
        loads_or_refuses(lambda: read_run_yaml(folder), AgentError)


# ---------------------------------------------------------------------------- maze loader


@FUZZ
@given(data=st.binary(max_size=4096))
def test_maze_load_random_bytes(work, data):
    _check_maze_bytes(work / "bytes.yaml", data)


@FUZZ
@given(text=st.text(max_size=2000))
def test_maze_from_text_random_text(text):
    loads_or_refuses(lambda: Maze.from_text(text), MazeError)


@FUZZ
@given(doc=YAML_VALUES)
def test_maze_from_text_random_yaml(doc):
    loads_or_refuses(lambda: Maze.from_text(dump(doc)), MazeError)


@FUZZ
@given(doc=MAZE_DOCS)
def test_maze_from_text_maze_shaped_yaml(doc):
    maze = loads_or_refuses(lambda: Maze.from_text(dump(doc)), MazeError)
    if maze is not None:
        assert Maze.from_text(maze.to_text(), default_name=maze.name) == maze


@FUZZ
@given(index=st.integers(0, len(MAZE_BYTES) - 1), ops=mutation_ops())
def test_maze_load_mutated_paper_files(work, index, ops):
    _check_maze_bytes(work / "mutated.yaml", mutate(MAZE_BYTES[index], ops))


@FUZZ
@given(index=st.integers(0, len(MAZE_BYTES) - 1), data=st.data())
def test_maze_from_text_changed_values(index, data):
    doc = change_values(data, yaml.safe_load(MAZE_BYTES[index]))
    loads_or_refuses(lambda: Maze.from_text(dump(doc)), MazeError)


# ---------------------------------------------------------------------------- run loader


@FUZZ
@given(ops=mutation_ops())
def test_load_run_mutated_run_yaml(run_copy, ops):
    folder = run_copy()
    (folder / "run.yaml").write_bytes(mutate((folder / "run.yaml").read_bytes(), ops))
    _check_run(folder)


@FUZZ
@given(data=st.data())
def test_load_run_changed_values(run_copy, data):
    folder = run_copy()
    doc = change_values(data, yaml.safe_load((folder / "run.yaml").read_text()))
    (folder / "run.yaml").write_text(dump(doc), encoding="utf-8")
    _check_run(folder)


@FUZZ
@given(doc=YAML_VALUES | st.binary(max_size=2048))
def test_load_run_random_run_yaml(run_copy, doc):
    folder = run_copy()
    (folder / "run.yaml").write_bytes(doc if isinstance(doc, bytes) else dump(doc).encode())
    _check_run(folder)


@FUZZ_SLOWER
@given(ops=mutation_ops(6))
def test_load_run_mutated_model_pt(run_copy, ops):
    folder = run_copy()
    (folder / "model.pt").write_bytes(mutate((folder / "model.pt").read_bytes(), ops))
    _check_run(folder)


@FUZZ_SLOWER
@given(data=st.data())
def test_load_run_model_pt_with_odd_tensors(run_copy, data):
    """Valid tensor files with the wrong contents: missing, extra, reshaped or non-float tensors."""
    folder = run_copy()
    weights = torch.load(folder / "model.pt", weights_only=True)
    for _ in range(data.draw(st.integers(1, 3))):
        key = data.draw(st.sampled_from(sorted(weights) + ["layers.4.weight", "extra"]))
        action = data.draw(st.sampled_from(["delete", "reshape", "dtype", "scalar"]))
        if action == "delete":
            weights.pop(key, None)
        elif action == "reshape":
            shape = data.draw(st.lists(st.integers(0, 20), min_size=0, max_size=3))
            weights[key] = torch.zeros(shape)
        elif action == "dtype":
            weights[key] = weights.get(key, torch.zeros(2, 2)).to(
                data.draw(st.sampled_from([torch.int64, torch.bool, torch.float16, torch.complex64]))
            )
        else:
            weights[key] = torch.tensor(data.draw(st.floats(allow_nan=True)))
    torch.save(weights, folder / "model.pt")
    _check_run(folder)


@FUZZ_SLOWER
@given(ops=mutation_ops(6))
def test_load_checkpoint_mutated(run_copy, ops):
    """``train --resume``'s loader: a damaged checkpoint.pt loads or raises AgentError."""
    folder = run_copy()
    ckpt = folder / "checkpoint" / "checkpoint.pt"
    ckpt.write_bytes(mutate(ckpt.read_bytes(), ops))
    config, maze, seed = read_run_yaml(folder)
    trainer = Trainer([maze], [config], [seed])
    loads_or_refuses(lambda: load_checkpoint(trainer, folder / "checkpoint"), AgentError)


@FUZZ_SLOWER
@given(ops=mutation_ops(6), doc=st.none() | YAML_VALUES)
def test_read_test_episodes_mutated(run_copy, ops, doc):
    """``test_episodes.json`` (the replay scene, ``screenshot --run``): its records or ValueError."""
    import json

    from agents.runs.evaluate import read_test_episodes

    folder = run_copy()
    path = folder / "test_episodes.json"
    if doc is None:
        path.write_bytes(mutate(path.read_bytes(), ops))
    else:
        data = json.loads(path.read_text())
        data["episodes"][0] = doc
        path.write_text(json.dumps(data, default=str))
    episodes = loads_or_refuses(lambda: read_test_episodes(folder), ValueError)
    for episode in episodes or []:  # what the callers do with a record
        [tuple(cell) for cell in episode.get("path") or []]


# ---------------------------------------------------------------------------- study loader


@FUZZ
@given(index=st.integers(0, len(STUDY_BYTES) - 1), ops=mutation_ops())
def test_load_study_mutated(work, index, ops):
    path = work / "study.yaml"
    path.write_bytes(mutate(STUDY_BYTES[index], ops))
    loads_or_refuses(lambda: load_study(path), AgentError)


@FUZZ
@given(index=st.integers(0, len(STUDY_BYTES) - 1), data=st.data())
def test_load_study_changed_values(work, index, data):
    path = work / "study.yaml"
    path.write_text(dump(change_values(data, yaml.safe_load(STUDY_BYTES[index]))), encoding="utf-8")
    loads_or_refuses(lambda: load_study(path), AgentError)


@FUZZ
@given(doc=YAML_VALUES | st.binary(max_size=2048))
def test_load_study_random(work, doc):
    path = work / "study.yaml"
    path.write_bytes(doc if isinstance(doc, bytes) else dump(doc).encode())
    loads_or_refuses(lambda: load_study(path), AgentError)


# ---------------------------------------------------------------------------- hand-made nasties


def _alias_bomb(levels: int = 9) -> str:
    """A flow list whose anchors expand to 9**9 values ("billion laughs") in ~600 bytes."""
    parts = ["&a0 [x, x, x, x, x, x, x, x, x]"]
    parts += [f"&a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]" for i in range(1, levels)]
    return "[" + ", ".join(parts) + "]"


BOMB = _alias_bomb()
SELF = "&s [*s]"
MAZE_HEAD = 'format: ddqna-maze/1\ngrid: ["SOG", "...", "..."]\n'
NASTY_MAZES = {
    "bomb in format": f'format: {BOMB}\ngrid: ["S.G", "...", "..."]\n',
    "bomb in name": MAZE_HEAD + f"name: {BOMB}\n",
    "bomb in seed": MAZE_HEAD + f"seed: {BOMB}\n",
    "bomb in a cell": MAZE_HEAD + f"dynamic_obstacles: [{{cell: {BOMB}}}]\n",
    "bomb in motion": MAZE_HEAD + f"dynamic_obstacles: [{{cell: [0, 1], motion: {BOMB}}}]\n",
    "bomb in waypoints": MAZE_HEAD
    + f"dynamic_obstacles: [{{cell: [0, 1], motion: patrol, waypoints: [{BOMB}]}}]\n",
    "self-reference": MAZE_HEAD + f"name: {SELF}\n",
    "self-referencing mapping": "&m {format: ddqna-maze/1, grid: *m}\n",
    "5000-digit seed": MAZE_HEAD + "seed: " + "1" * 5000 + "\n",
    "impossible date": MAZE_HEAD + "name: 2024-13-45\n",
    "deep nesting": MAZE_HEAD + "name: " + "[" * 5000 + "]" * 5000 + "\n",
    "python tag": MAZE_HEAD + "name: !!python/object/apply:os.system ['true']\n",
    "empty !!int": MAZE_HEAD + "seed: !!int\n",
    "empty !!float": MAZE_HEAD + "seed: !!float\n",
    "!!bool maybe": MAZE_HEAD + "name: !!bool maybe\n",
    "!!timestamp x": MAZE_HEAD + "name: !!timestamp x\n",
}


@pytest.mark.parametrize("name", sorted(NASTY_MAZES))
def test_nasty_maze_documents(name):
    assert loads_or_refuses(lambda: Maze.from_text(NASTY_MAZES[name]), MazeError) is None


@pytest.mark.parametrize(
    "old,new",
    [
        ("format: ddqna-run/1", f"format: {BOMB}"),
        ("  hidden: 16", f"  hidden: {BOMB}"),
        ("  algo: ddqna", f"  algo: {BOMB}"),
        ("format: ddqna-run/1", f"format: {SELF}"),
        ("seed: 1\n", "seed: " + "9" * 5000 + "\n"),
        ("seed: 1\n", "seed: -1\n"),
        ("  name: env-01", f"  name: {BOMB}"),
    ],
)
def test_nasty_run_yaml(run_copy, old, new):
    folder = run_copy()
    text = (folder / "run.yaml").read_text()
    assert old in text
    (folder / "run.yaml").write_text(text.replace(old, new, 1))
    assert loads_or_refuses(lambda: load_run(folder), AgentError) is None


@pytest.mark.parametrize(
    "old,new",
    [
        ("name: smoke", f"name: {BOMB}"),
        ("seeds: 2", f"seeds: {BOMB}"),
        ("tables: [algorithms]", f"tables: {BOMB}"),
        ("  max_steps: 200", f"  max_steps: {BOMB}"),
        ("episodes: 40", f"episodes: {BOMB}"),
        ("tables: [algorithms]", f"tables: [algorithms]\ngrid: {{p: {BOMB}}}"),
        ("tables: [algorithms]", f"tables: [algorithms]\ngrid: {{p: {SELF}}}"),
        ("tables: [algorithms]", f"tables: [algorithms]\ngrid: {{hidden: [{SELF}]}}"),
        ("algos: [ddqna, ppo]", "algos: [&x {algo: ddqna, grid: {hidden: [*x]}}]"),
        ("seeds: 2", "seeds: " + "7" * 5000),
    ],
)
def test_nasty_study(work, old, new):
    text = (ROOT / "assets" / "experiments" / "smoke.yaml").read_text()
    assert old in text
    path = work / "nasty-study.yaml"
    path.write_text(text.replace(old, new, 1))
    assert loads_or_refuses(lambda: load_study(path), AgentError) is None


# ---------------------------------------------------------------------------- the commands


def _assert_ok_or_one_line(proc, what: str) -> None:
    assert "Traceback" not in proc.stderr, f"{what}:\n{proc.stderr}"
    if proc.returncode != 0:
        assert proc.returncode == 2, f"{what}: exit {proc.returncode}\n{proc.stderr}"
        assert len([line for line in proc.stderr.splitlines() if line.strip()]) == 1, (
            f"{what}:\n{proc.stderr}"
        )


def _fuzzed_maze_files(folder: Path, count: int, seed: int) -> list[Path]:
    rng = random.Random(seed)
    files = []
    for i in range(count):
        data = mutate(rng.choice(MAZE_BYTES), random_ops(rng))
        path = folder / f"fuzz-{i:02d}.yaml"
        path.write_bytes(data)
        files.append(path)
    files.append(folder / "alias-bomb.yaml")
    files[-1].write_text(NASTY_MAZES["bomb in name"])
    return files


@pytest.mark.slow
def test_commands_given_fuzzed_maze_files(tmp_path):
    """``plan F`` for 20 fuzzed maze files (and an alias bomb), ``test astar-static --maze F`` for 8 of them."""
    files = _fuzzed_maze_files(tmp_path, 20, seed=7)
    outcomes = []
    for i, path in enumerate(files):
        proc = command("plan", str(path))
        _assert_ok_or_one_line(proc, f"plan {path.name}")
        outcomes.append(proc.returncode)
        if i % 3 == 0 or path.name == "alias-bomb.yaml":
            proc = command(
                "test",
                "astar-static",
                "--maze",
                str(path),
                "--episodes",
                "1",
                "--out",
                str(tmp_path / f"out-{i}"),
            )
            _assert_ok_or_one_line(proc, f"test astar-static --maze {path.name}")
    assert 2 in outcomes  # the fuzzer did produce broken files


@pytest.mark.slow
def test_test_command_given_fuzzed_run_folders(trained_run, tmp_path):
    """``test DIR --episodes 1`` for run folders with a mutated run.yaml or model.pt."""
    rng = random.Random(11)
    exits = []
    for i in range(4):
        folder = tmp_path / f"run-{i}"
        shutil.copytree(trained_run, folder)
        name = "run.yaml" if i % 2 == 0 else "model.pt"
        (folder / name).write_bytes(mutate((folder / name).read_bytes(), random_ops(rng, 4)))
        proc = command("test", str(folder), "--episodes", "1")
        _assert_ok_or_one_line(proc, f"test {folder.name} ({name} mutated)")
        exits.append(proc.returncode)
    assert 2 in exits


@pytest.mark.slow
def test_test_command_given_alias_bomb_run_yaml(trained_run, tmp_path):
    folder = tmp_path / "bomb"
    shutil.copytree(trained_run, folder)
    text = (folder / "run.yaml").read_text()
    (folder / "run.yaml").write_text(text.replace("format: ddqna-run/1", f"format: {BOMB}", 1))
    assert_one_line_error(command("test", str(folder), "--episodes", "1"), "aliases")


# ---------------------------------------------------------------------------- odd command-line values


def test_config_loaders_refuse_odd_yaml(work):
    """``--config FILE`` and ``--set KEY=VALUE`` go through YAML too."""
    from agents.learning.config import parse_overrides

    for value in ("[", "{a: ", "&s [*s]", "1" * 5000, "2024-13-45", BOMB):
        result = loads_or_refuses(lambda: parse_overrides([f"hidden={value}"]), AgentError)
        if result is not None:  # parsed to something: AgentConfig refuses it
            loads_or_refuses(lambda: AgentConfig.for_algo("ddqna", **result), AgentError)
    config = work / "config.yaml"
    for text in (
        "1: 2\n",
        "hidden: " + BOMB + "\n",
        "[" * 5000 + "]" * 5000 + "\n",
        "hidden: &s [*s]\n",
        "- a\n",
    ):
        config.write_text(text)
        assert loads_or_refuses(lambda: AgentConfig.from_yaml(config), AgentError) is None


@pytest.mark.slow
def test_command_line_values_that_were_tracebacks(tmp_path):
    assert_one_line_error(
        main_py("train", ENV01, "--seed", "-1", "--out", str(tmp_path / "a"), "--quiet"), "non-negative"
    )
    assert_one_line_error(
        main_py("test", "astar-static", "--maze", ENV01, "--seed", "-1", "--out", str(tmp_path / "b")),
        "non-negative",
    )
    assert_one_line_error(
        main_py("train", ENV01, "--set", "hidden=[", "--out", str(tmp_path / "c"), "--quiet"), "--set"
    )
    (tmp_path / "c.yaml").write_text("1: 2\n")
    assert_one_line_error(
        main_py(
            "train", ENV01, "--config", str(tmp_path / "c.yaml"), "--out", str(tmp_path / "d"), "--quiet"
        ),
        "c.yaml",
    )
    assert not any((tmp_path / name).exists() for name in "abcd")
