"""The hand validation of the three file formats stays small: their shape is the schemas'.

The maze file, the agent settings and the study config state their shape as pydantic models
(``sim.maze_schema``, ``agents.learning.config``, ``agents.study.config_schema``). What is left
in code is what a schema cannot say (a path from the start to the goal, a maze glob that
matches, a grid value that makes a config). This test counts that code and holds it to a
budget, so the schemas do not slowly turn back into hand-written checks.

What counts, in the modules that read the three formats (``FORMAT_MODULES``): every line of a
``raise`` statement, the test of every ``if`` whose body raises, and every line of a pydantic
validator's body (``field_validator`` / ``model_validator``). Blank lines, comments and
docstrings never count. ``python tests/test_validation_budget.py`` prints the count per module.
"""

from __future__ import annotations

import ast
import io
import tokenize
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: the modules that read the maze file, the agent settings and the study config
FORMAT_MODULES = (
    "infra/schema.py",
    "sim/maze.py",
    "sim/maze_schema.py",
    "sim/motions.py",
    "sim/options.py",
    "agents/learning/config.py",
    "agents/study/config.py",
    "agents/study/config_schema.py",
)
#: the most lines of hand validation the three formats may have
BUDGET = 250
VALIDATORS = {"field_validator", "model_validator"}


def _code_lines(source: str) -> set[int]:
    """The lines that hold a token of code (not a comment, a blank or a docstring alone)."""
    lines: set[int] = set()
    for token in tokenize.generate_tokens(io.StringIO(source).readline):
        if token.type not in (
            tokenize.COMMENT,
            tokenize.NL,
            tokenize.NEWLINE,
            tokenize.INDENT,
            tokenize.DEDENT,
        ):
            lines.update(range(token.start[0], token.end[0] + 1))
    tree = ast.parse(source)
    for node in ast.walk(tree):  # docstrings are expressions that are lone string constants
        if (
            isinstance(node, ast.Expr)
            and isinstance(node.value, ast.Constant)
            and isinstance(node.value.value, str)
        ):
            lines.difference_update(range(node.lineno, node.end_lineno + 1))
    return lines


def _span(node: ast.AST) -> set[int]:
    return set(range(node.lineno, node.end_lineno + 1))


def _is_validator(node: ast.AST) -> bool:
    if not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
        return False
    for deco in node.decorator_list:
        target = deco.func if isinstance(deco, ast.Call) else deco
        name = target.attr if isinstance(target, ast.Attribute) else getattr(target, "id", "")
        if name in VALIDATORS:
            return True
    return False


def validation_lines(source: str) -> set[int]:
    """The code lines of ``source`` that validate: raises, the tests of ifs that raise, and
    pydantic validators' bodies."""
    tree = ast.parse(source)
    checking: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Raise):
            checking |= _span(node)
        elif isinstance(node, ast.If) and any(isinstance(s, ast.Raise) for s in node.body):
            checking |= _span(node.test)
        elif _is_validator(node):
            for statement in node.body:
                checking |= _span(statement)
    return checking & _code_lines(source)


#: functions that only word a problem (they hold no raise of their own)
TRANSLATORS = {"_word", "refusal", "_refusal", "checked", "allowed", "_num", "spell"}


def function_lines(source: str) -> set[int]:
    """The wider count: every code line of each function that raises or words a problem,
    the loops and assembly around its checks included (how the first review counted)."""
    tree = ast.parse(source)
    lines: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.FunctionDef) and (
            node.name in TRANSLATORS or any(isinstance(n, ast.Raise) for n in ast.walk(node))
        ):
            lines |= _span(node)
    return lines & _code_lines(source)


def count() -> dict[str, int]:
    """Lines of hand validation per format module."""
    return {name: len(validation_lines((ROOT / name).read_text())) for name in FORMAT_MODULES}


def test_counter_sees_raises_guards_and_validators() -> None:
    source = (
        "from pydantic import field_validator\n"
        "def f(x):\n"
        '    """A docstring."""\n'
        "    # a comment\n"
        "    if (x <\n"
        "            0):\n"
        "        y = 1\n"
        "        raise ValueError(\n"
        "            'negative')\n"
        "    return x\n"
        "class M:\n"
        "    @field_validator('x')\n"
        "    def g(cls, v):\n"
        '        """Doc."""\n'
        "        return v\n"
    )
    # the if's two test lines, the raise's two lines, the validator's one code line
    assert sorted(validation_lines(source)) == [5, 6, 8, 9, 15]


def test_the_three_formats_keep_to_the_budget() -> None:
    per_module = count()  # a module moved away fails here, reading it
    assert sum(per_module.values()) <= BUDGET, per_module


if __name__ == "__main__":
    counts = count()
    wide = {name: len(function_lines((ROOT / name).read_text())) for name in FORMAT_MODULES}
    print("checks  functions  module")
    for module, lines in counts.items():
        print(f"{lines:6d}  {wide[module]:9d}  {module}")
    print(f"{sum(counts.values()):6d}  {sum(wide.values()):9d}  in all (budget {BUDGET} for the checks)")
