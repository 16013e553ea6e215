"""The one reader of the YAML files the program is handed: maze files, ``run.yaml``, configs.

:func:`read_yaml` reads a file (regular files only, at most ``limit`` bytes, UTF-8) and parses
it with :func:`safe_load`; every problem raises :class:`YamlFileError` with one line made by
:func:`yaml_problem`, naming the file, the line and what to fix. Each loader checks the
parsed data against its own schema and wraps the error in its own type.

``yaml.safe_load`` never runs code, but two things in a small document still break a loader
with an exception that is not a YAML error, or hang it:

- an anchor (``&a``) and its aliases (``*a``) share one object, so a few hundred bytes can
  stand for billions of values (the "billion laughs"), or for a list that contains itself;
  whatever walks the data next (``repr`` in an error message, ``json.dumps``) hangs, runs
  out of memory or raises ``ValueError``;
- a key given twice in one mapping: YAML keeps the last one without a word, so a file that
  says a thing twice would mean its second saying;
- a scalar that YAML resolves to an int or a date but Python cannot build (an integer of
  more than 4300 digits, ``2024-13-45``) raises a plain ``ValueError``; an explicit tag on
  a value that does not fit it (``!!int`` with nothing after it, ``!!bool maybe``,
  ``!!timestamp x``) raises ``IndexError``, ``KeyError`` or ``AttributeError`` inside PyYAML.

:func:`safe_load` refuses all three with a ``yaml.YAMLError`` (a ``MarkedYAMLError`` carrying the
line), so each loader's existing "not valid YAML" handling reports them.
"""

from __future__ import annotations

import os
from typing import Any, NamedTuple

import yaml
from yaml.constructor import ConstructorError
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode

from infra.fileio import NotAFileError, read_input_bytes

#: A document may hold at most this many values once its aliases are expanded.
MAX_YAML_VALUES = 100_000


#: No file of the program nests its values deeper than this. Deeper is refused as it is read:
#: PyYAML's scanner looks ahead over every open ``[`` or ``{`` (a 5000-deep ``[[[…`` took
#: seconds, quadratic in the depth) and its composer recurses once per level.
MAX_YAML_DEPTH = 100


class TooDeepError(RecursionError):
    """A document nested deeper than :data:`MAX_YAML_DEPTH`: handled wherever the interpreter's
    own recursion limit is (one message, "nested too deeply")."""


class _Loader(yaml.SafeLoader):
    """The safe loader, with scalar constructors that fail as YAML errors and a nesting limit."""

    def __init__(self, stream: Any):
        super().__init__(stream)
        self._depth = 0

    def fetch_flow_collection_start(self, TokenClass: Any) -> None:  # noqa: N803 (PyYAML's name)
        if self.flow_level >= MAX_YAML_DEPTH:
            raise TooDeepError(f"more than {MAX_YAML_DEPTH} levels of [ or {{")
        super().fetch_flow_collection_start(TokenClass)

    def compose_node(self, parent: Node | None, index: Any) -> Node:
        if not self.check_event(yaml.MappingStartEvent, yaml.SequenceStartEvent):
            return super().compose_node(parent, index)  # a scalar or an alias: no new level
        self._depth += 1
        try:
            if self._depth > MAX_YAML_DEPTH:
                raise TooDeepError(f"more than {MAX_YAML_DEPTH} levels")
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1


def _guarded(tag: str):
    base = yaml.SafeLoader.yaml_constructors[tag]

    def construct(loader: yaml.SafeLoader, node: Node) -> Any:
        try:
            return base(loader, node)
        except yaml.YAMLError:
            raise
        except Exception as exc:  # int('1' * 5000), date(2024, 13, 45), '!!int' alone, '!!bool maybe'
            text = str(node.value)
            shown = text if len(text) <= 40 else text[:37] + "..."
            detail = (
                f" ({str(exc)[:80]})" if isinstance(exc, ValueError) else ""
            )  # PyYAML's own slips say nothing useful
            raise ConstructorError(
                None, None, f"{shown!r} is not a usable {tag.rsplit(':', 1)[-1]}{detail}", node.start_mark
            ) from None

    return construct


for _tag in (
    "tag:yaml.org,2002:int",
    "tag:yaml.org,2002:float",
    "tag:yaml.org,2002:bool",
    "tag:yaml.org,2002:timestamp",
):
    _Loader.add_constructor(_tag, _guarded(_tag))


def expansion_problem(root: Node | None, limit: int = MAX_YAML_VALUES) -> ConstructorError | None:
    """Why the composed document ``root`` cannot be used as plain data, or ``None``.

    Counts every node as if each alias were a copy of its anchor (memoised, so the walk is
    linear in the document) and reports a node that contains itself.
    """
    if root is None:
        return None
    sizes: dict[int, int] = {}
    open_nodes: set[int] = set()
    aliased = False  # a node reached twice: the document uses an alias
    stack: list[tuple[Node, bool]] = [(root, False)]
    while stack:
        node, finished = stack.pop()
        if not isinstance(node, (MappingNode, SequenceNode)):
            continue
        key = id(node)
        children = (
            [c for pair in node.value for c in pair] if isinstance(node, MappingNode) else list(node.value)
        )
        if finished:
            open_nodes.discard(key)
            sizes[key] = 1 + sum(sizes.get(id(c), 1) for c in children)
            if sizes[key] > limit:
                if not aliased:  # plainly long (a 40,000-entry list): say so, not "aliases"
                    return ConstructorError(
                        None,
                        None,
                        f"holds more than {limit} values; no maze, run or settings file needs that many",
                        node.start_mark,
                    )
                return ConstructorError(
                    None,
                    None,
                    f"its anchors and aliases (&name, *name) expand to more than {limit} values; write the values out",
                    node.start_mark,
                )
            continue
        if key in sizes:
            aliased = True
            continue
        if key in open_nodes:
            return ConstructorError(
                None,
                None,
                "an alias (*name) refers to a value that contains it; write the values out",
                node.start_mark,
            )
        open_nodes.add(key)
        stack.append((node, True))
        stack.extend((c, False) for c in children if isinstance(c, (MappingNode, SequenceNode)))
    return None


class DuplicateKeyError(ConstructorError):
    """A mapping that gives one key twice (``key`` is the key's text)."""

    def __init__(self, key: str, mark: Any):
        super().__init__(None, None, f"key {key!r} appears twice; keep one", mark)
        self.key = key


def duplicate_key_problem(root: Node | None) -> DuplicateKeyError | None:
    """The first mapping key of the composed document ``root`` given twice in its mapping
    (same tag and text: ``1`` and ``"1"`` differ), or ``None``."""
    seen: set[int] = set()
    stack = [root] if root is not None else []
    while stack:
        node = stack.pop()
        if id(node) in seen:  # an alias: its anchor was checked
            continue
        seen.add(id(node))
        if isinstance(node, MappingNode):
            keys: set[tuple[str, str]] = set()
            for key, value in node.value:
                if isinstance(key, ScalarNode):
                    if (key.tag, key.value) in keys:
                        return DuplicateKeyError(key.value, key.start_mark)
                    keys.add((key.tag, key.value))
                stack.append(value)
        elif isinstance(node, SequenceNode):
            stack.extend(node.value)
    return None


def safe_load(text: str | bytes) -> Any:
    """``yaml.safe_load(text)``, refusing alias bombs, self-references, keys given twice and
    unbuildable scalars.

    Every problem raises a ``yaml.YAMLError``.
    """
    loader = _Loader(text)
    try:
        root = loader.get_single_node()
        problem = expansion_problem(root) or duplicate_key_problem(root)
        if problem is not None:
            raise problem
        return None if root is None else loader.construct_document(root)
    finally:
        loader.dispose()


class YamlFileError(ValueError):
    """A YAML input that cannot be read as plain data; the message is one line for the user.

    ``kind`` says which check failed: ``missing``, ``unreadable``, ``size``, ``binary``,
    ``encoding``, ``yaml``, ``duplicate`` (a key given twice) or ``depth``."""

    def __init__(self, message: str, kind: str):
        super().__init__(message)
        self.kind = kind


class YamlFile(NamedTuple):
    """A parsed YAML file: its data and the bytes it was parsed from (for fingerprints)."""

    data: Any
    raw: bytes


def yaml_problem(source: str, exc: BaseException, text: str | None = None) -> str:
    """The one error line of a YAML document that did not parse: where it broke and what to fix."""
    if isinstance(exc, RecursionError):
        return f"{source}: nested too deeply; write the values out flat"
    if isinstance(exc, DuplicateKeyError):  # valid YAML, so no hint about quotes and colons
        return f"{source}: line {exc.problem_mark.line + 1}: {exc.problem}"
    mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
    if mark is not None:
        where = f"line {mark.line + 1}, column {mark.column + 1}"
    elif isinstance(getattr(exc, "position", None), int) and text is not None:  # yaml.reader.ReaderError
        where = f"line {text.count(chr(10), 0, exc.position) + 1}"
    else:
        where = "somewhere"
    problem = getattr(exc, "problem", None) or getattr(exc, "reason", None) or str(exc).splitlines()[0]
    if isinstance(getattr(exc, "character", None), int):
        problem = f"character {exc.character:#06x}: {problem}"
    return f"{source}: {where}: not valid YAML ({str(problem)[:160]}); check quotes, colons and indentation"


def _size_text(limit: int) -> str:
    """``1 MiB (1048576 bytes)``, or ``4096 bytes``."""
    mib = f"{limit >> 20} MiB (" if limit >= 1 << 20 and not limit % (1 << 20) else "("
    return f"{mib}{limit} bytes)" if mib != "(" else f"{limit} bytes"


def parse_yaml(text: str, source: str) -> Any:
    """:func:`safe_load` of ``text``; a YAML error or deep nesting raises :class:`YamlFileError`."""
    try:
        return safe_load(text)
    except yaml.YAMLError as exc:
        kind = "duplicate" if isinstance(exc, DuplicateKeyError) else "yaml"
        raise YamlFileError(yaml_problem(source, exc, text), kind) from None
    except RecursionError as exc:
        raise YamlFileError(yaml_problem(source, exc), "depth") from None


def read_yaml_text(path: str | os.PathLike, limit: int, what: str) -> tuple[str, bytes]:
    """The text of the YAML file ``path`` (and its bytes), refusing what cannot be ``what``:
    a missing or unreadable file, anything but a regular file, more than ``limit`` bytes, a
    NUL byte, text that is not UTF-8."""
    source = str(path)
    try:
        raw = read_input_bytes(path, limit)
    except FileNotFoundError:
        raise YamlFileError(
            f"{source}: no such file; check the path ({what} was expected)", "missing"
        ) from None
    except NotAFileError as exc:
        raise YamlFileError(f"{source}: is {exc.kind}, not {what}", "unreadable") from None
    except PermissionError:
        raise YamlFileError(f"{source}: cannot be read (permission denied)", "unreadable") from None
    except OSError as exc:
        raise YamlFileError(f"{source}: cannot be read ({exc.strerror or exc})", "unreadable") from None
    if len(raw) > limit:
        raise YamlFileError(f"{source}: larger than {_size_text(limit)}; not {what}", "size")
    if b"\x00" in raw:
        raise YamlFileError(f"{source}: is a binary file, not {what}", "binary")
    try:
        return raw.decode("utf-8"), raw
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        raise YamlFileError(
            f"{source}: line {line}: byte {exc.start} is not UTF-8; save {what} as UTF-8 text", "encoding"
        ) from None


def read_yaml(path: str | os.PathLike, limit: int, what: str) -> YamlFile:
    """Read and parse the YAML file ``path`` of at most ``limit`` bytes, which should be ``what``
    ("a maze file", "an experiment config"); every problem raises :class:`YamlFileError`."""
    text, raw = read_yaml_text(path, limit, what)
    return YamlFile(parse_yaml(text, str(path)), raw)
