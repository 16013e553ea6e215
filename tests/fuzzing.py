"""What the fuzz tests feed the loaders and the commands: byte mutations, random and
maze-shaped YAML and hand-made nasty documents.

Every loader a user can hand a file to either loads it or raises the project's own error
with a non-empty, one-line message: never another exception type, never a hang (a call that
hangs runs into the test's timeout, pytest-timeout's in ``pytest.ini``, far above any real load).
Everything is seeded (``derandomize=True`` and a fixed ``random.Random``), so a failure
reproduces. The example counts scale with the Hypothesis profile (``tests/conftest.py``):
50 and 12 by default, 200 and 50 under ``CI=true``.
"""

from __future__ import annotations

import random
from typing import Any, Callable

import yaml
from hypothesis import HealthCheck, settings
from hypothesis import strategies as st
from test_cli_agents import main_py

from sim.maze import FORMAT, MOTIONS

from conftest import ROOT

PAPER = ROOT / "saves" / "mazes" / "paper"
MAZE_FILES = sorted(PAPER.glob("*.yaml"))
MAZE_BYTES = [p.read_bytes() for p in MAZE_FILES]
STUDY_FILES = sorted((ROOT / "assets" / "experiments").glob("*.yaml"))
STUDY_BYTES = [p.read_bytes() for p in STUDY_FILES]
ENV01 = str(PAPER / "env-01.yaml")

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


def command(*args: str):
    """``main.py ARGS`` in this process."""
    return main_py(*args)


def loads_or_refuses(load: Callable[[], Any], error: type[Exception]) -> Any:
    """Run ``load()``: its result, or ``None`` when it raised ``error`` with a one-line message.

    Any other exception propagates and fails the test.
    """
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


def _flip_bit(out: bytearray, pos: int, where: float, payload: int) -> bytearray:
    out[pos] ^= 1 << (payload % 8)
    return out


def _insert_byte(out: bytearray, pos: int, where: float, payload: int) -> bytearray:
    out.insert(pos, payload % 256)
    return out


def _delete_bytes(out: bytearray, pos: int, where: float, payload: int) -> bytearray:
    del out[pos : pos + 1 + payload % 16]
    return out


def _insert_token(out: bytearray, pos: int, where: float, payload: int) -> bytearray:
    out[pos:pos] = TOKENS[payload % len(TOKENS)]
    return out


def _on_lines(change):
    """A mutation of the line at ``where`` (the lines of ``out``, changed in place by ``change``)."""

    def mutation(out: bytearray, pos: int, where: float, payload: int) -> bytearray:
        lines = bytes(out).split(b"\n")
        change(lines, min(int(where * len(lines)), len(lines) - 1), payload)
        return bytearray(b"\n".join(lines))

    return mutation


def _swap_with_next(lines: list[bytes], i: int, payload: int) -> None:
    if i + 1 < len(lines):
        lines[i], lines[i + 1] = lines[i + 1], lines[i]


def _truncate(out: bytearray, pos: int, where: float, payload: int) -> bytearray:
    del out[pos:]
    return out


def _change_number(out: bytearray, pos: int, where: float, payload: int) -> bytearray:
    """The number at or after ``pos`` becomes one of ``NUMBERS``."""
    start = next((j for j in range(pos, len(out)) if chr(out[j]).isdigit()), None)
    if start is not None:
        end = start
        while end < len(out) and chr(out[end]).isdigit():
            end += 1
        out[start:end] = NUMBERS[payload % len(NUMBERS)]
    return out


def _change_grid_cell(out: bytearray, pos: int, where: float, payload: int) -> bytearray:
    """The grid character at or after ``pos`` becomes another (or a stray one)."""
    j = next((j for j in range(pos, len(out)) if out[j] in b".#SGO"), None)
    if j is not None:
        out[j] = b".#SGOx "[payload % 7]
    return out


#: the mutation kinds, by ``kind % 10``
MUTATIONS = (
    _flip_bit,
    _insert_byte,
    _delete_bytes,
    _insert_token,
    _on_lines(lambda lines, i, payload: lines.__delitem__(i)),
    _on_lines(lambda lines, i, payload: lines.insert(i, lines[payload % len(lines)])),
    _on_lines(_swap_with_next),
    _truncate,
    _change_number,
    _change_grid_cell,
)


def mutate(data: bytes, ops: list[tuple[int, float, int]]) -> bytes:
    """Apply mutation ``ops`` (kind, position in 0..1, payload) to ``data``.

    Kinds (``MUTATIONS``): flip a bit, insert a byte, delete bytes, insert a token, delete /
    duplicate / swap lines, truncate, change a number, change a grid cell.
    """
    out = bytearray(data)
    for kind, where, payload in ops:
        if not out:
            out = bytearray(b"\n")
        pos = min(int(where * len(out)), len(out) - 1)
        out = MUTATIONS[kind % 10](out, pos, where, payload)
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
                    "motion": st.sampled_from(tuple(MOTIONS)) | YAML_VALUES,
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


# ---------------------------------------------------------------------------- hand-made nasties


def alias_bomb(levels: int = 9) -> str:
    """A flow list whose anchors expand to 9**9 values ("billion laughs") in ~600 bytes."""
    parts = ["&a0 [x, x, x, x, x, x, x, x, x]"]
    parts += [f"&a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]" for i in range(1, levels)]
    return "[" + ", ".join(parts) + "]"


BOMB = alias_bomb()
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
