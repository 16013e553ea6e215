"""``safe_load`` for YAML files the program is handed: maze files, ``run.yaml``, configs.

``yaml.safe_load`` never runs code, but two things in a small document still break a loader
with an exception that is not a YAML error, or hang it:

- an anchor (``&a``) and its aliases (``*a``) share one object, so a few hundred bytes can
  stand for billions of values (the "billion laughs"), or for a list that contains itself;
  whatever walks the data next (``repr`` in an error message, ``json.dumps``) hangs, runs
  out of memory or raises ``ValueError``;
- a scalar that YAML resolves to an int or a date but Python cannot build (an integer of
  more than 4300 digits, ``2024-13-45``) raises a plain ``ValueError``; an explicit tag on
  a value that does not fit it (``!!int`` with nothing after it, ``!!bool maybe``,
  ``!!timestamp x``) raises ``IndexError``, ``KeyError`` or ``AttributeError`` inside PyYAML.

:func:`safe_load` refuses both with a ``yaml.YAMLError`` (a ``MarkedYAMLError`` carrying the
line), so each loader's existing "not valid YAML" handling reports them.
"""

from __future__ import annotations

from typing import Any

import yaml
from yaml.constructor import ConstructorError
from yaml.nodes import MappingNode, Node, SequenceNode

#: A document may hold at most this many values once its aliases are expanded.
MAX_YAML_VALUES = 100_000


class _Loader(yaml.SafeLoader):
    """The safe loader, with scalar constructors that fail as YAML errors."""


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


def safe_load(text: str | bytes) -> Any:
    """``yaml.safe_load(text)``, refusing alias bombs, self-references and unbuildable scalars.

    Every problem raises a ``yaml.YAMLError``.
    """
    loader = _Loader(text)
    try:
        root = loader.get_single_node()
        problem = expansion_problem(root)
        if problem is not None:
            raise problem
        return None if root is None else loader.construct_document(root)
    finally:
        loader.dispose()
