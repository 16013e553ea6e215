"""Plain data read through a pydantic model, refused in one line.

The three file formats a user writes (maze files, agent settings, study configs) state their
shape as pydantic models: types, ranges, required and unknown keys. pydantic's
``ValidationError`` lists every problem over several lines with its own words; a user sees
one line instead. ``checked`` validates, takes the first error as a :class:`Problem` (where
and what) and hands it to the format's ``word`` function, which returns the format's own error
(``MazeError``, ``AgentError``) in the format's own phrasing.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from types import UnionType
from typing import Any, Literal, TypeVar, Union, get_args, get_origin

from pydantic import BaseModel, ValidationError
from pydantic.fields import FieldInfo

M = TypeVar("M", bound=BaseModel)


@dataclass(frozen=True)
class Problem:
    """The first thing wrong with some data, as pydantic found it."""

    loc: tuple[str | int, ...]
    """Where, from the top: field names and list indexes (``("algos", 2, "grid")``)."""
    kind: str
    """pydantic's error type: ``missing``, ``extra_forbidden``, ``value_error``, ``int_type``..."""
    value: Any
    """The value found there (for ``missing``, the mapping it is missing from)."""
    text: str
    """A validator's own sentence for ``value_error``; pydantic's words otherwise."""
    ctx: dict[str, Any]
    """pydantic's details (``max_length``, ``actual_length``...)."""
    root: Any = None
    """All the data validated (for :meth:`at`)."""

    @property
    def where(self) -> str:
        """The place as the messages spell it: ``dynamic_obstacles[2].waypoints[0]``."""
        return spell(self.loc)

    @property
    def field(self) -> str:
        """The last field name of :attr:`loc` (``waypoints`` for ``obstacles[2].waypoints[0]``)."""
        return next((str(p) for p in reversed(self.loc) if isinstance(p, str)), "")

    def at(self, depth: int) -> Any:
        """The input at ``loc[:depth]``: the keys and indexes that lead through the data are
        followed, pydantic's own labels (a union member's name, ``[key]``) skipped."""
        node = self.root
        for part in self.loc[:depth]:
            if (isinstance(node, dict) and part in node) or (
                isinstance(node, list) and isinstance(part, int)
            ):
                node = node[part]
        return node


def spell(loc: tuple[str | int, ...]) -> str:
    """``("algos", 2, "grid")`` -> ``algos[2].grid``."""
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else f".{part}" if out else str(part)
    return out


def key_problem(problem: Problem, keys: list[str], missing: dict[str, str]) -> str | None:
    """A missing or unknown key in the words every format uses, after its parent's place
    (``algos[0]: unknown key 'x'; known keys are algo, grid``), or None for another problem.
    ``keys``: the keys allowed where it is; ``missing``: what to write for a missing key, by key."""
    if problem.kind not in ("missing", "extra_forbidden"):
        return None
    name, parent = problem.loc[-1], spell(problem.loc[:-1])
    if problem.kind == "missing":
        text = f"field {name!r} is missing" + (f"; {missing[name]}" if name in missing else "")
    else:
        text = f"unknown key {name!r}; known keys are {', '.join(keys)}"
    return f"{parent}: {text}" if parent else text


def checked(model: type[M], data: Any, word: Callable[[Problem], Exception]) -> M:
    """``data`` validated by ``model``, or ``word(problem)`` raised for its first problem."""
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        error = exc.errors(include_url=False)[0]
        ctx = error.get("ctx") or {}
        # a key that is not text (`1: x`) is no known key
        kind = "extra_forbidden" if error["type"] == "invalid_key" else error["type"]
        text = str(ctx["error"]) if kind == "value_error" else error["msg"]
        raise word(Problem(tuple(error["loc"]), kind, error.get("input"), text, ctx, data)) from None


def allowed(field: FieldInfo) -> str:
    """What a field accepts, in words: its description, else from its type and bounds
    ("an integer in [1, 4096]", "a number in [0, 1)", "true or false", "one of a, b")."""
    kind = field.annotation
    if get_origin(kind) in (Union, UnionType):  # ``int | None``: the int's words
        kind = next(k for k in get_args(kind) if k is not type(None))
    if field.description or kind is bool or get_origin(kind) is Literal:
        return field.description or (
            "true or false" if kind is bool else f"one of {', '.join(get_args(kind))}"
        )
    bound = {k: getattr(m, k) for m in field.metadata for k in ("ge", "gt", "le", "lt") if hasattr(m, k)}
    noun = {int: "an integer", float: "a number", str: "text"}.get(kind, "a value")
    if not bound:
        return noun
    low, high = bound.get("ge", bound.get("gt")), bound.get("le", bound.get("lt"))
    return (
        f"{noun} in {'[' if 'ge' in bound else '('}{_num(low)}, {_num(high)}{']' if 'le' in bound else ')'}"
    )


def _num(value: float) -> str:
    return str(int(value)) if float(value).is_integer() else str(value)
