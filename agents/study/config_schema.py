"""The study config's schema (``ddqna-experiment/1``, see ``agents.study.config``).

``StudyFile`` and ``AlgoSpec`` state the config's shape for pydantic: the keys (unknown ones
refused), the format line, the ranges of the counts, the report sections, test modes and
protocols, the seeds (a count or a list, no seed twice), the settings and grid mappings (text
keys; a grid lists scalars, each once); a single name where a list is expected is a list of
one. What needs the rest of the program stays code in ``agents.study.config``: the maze files
and globs, the algorithm registry, the setting names and each grid value made into an
``AgentConfig``. Every problem is one ``AgentError`` line, ``FILE: FIELD: what is wrong and
what to write``: pydantic's kind of problem worded by ``WORDS``, else by the field's description.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated, Any, Literal, get_args

from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Discriminator,
    Field,
    StringConstraints,
    Tag,
    model_validator,
)
from pydantic_core import PydanticCustomError

from agents.errors import AgentError
from agents.learning.algorithms import ALGORITHMS
from agents.learning.config import AgentConfig
from infra.schema import Problem, allowed, key_problem, spell

EXPERIMENT_FORMAT = "ddqna-experiment/1"
#: the report's sections a config may ask for (``agents.study.report.sections``)
Table = Literal["algorithms", "ablation-p", "scalability", "reward-shaping"]
TABLES = get_args(Table)
#: ``independent``: every (maze, seed) trains from scratch; ``sequential``: the paper's Section
#: 4.1, one agent per (algorithm cell, seed) through the study's mazes in order
Protocol = Literal["independent", "sequential"]
PROTOCOLS = get_args(Protocol)
#: the tests a study may add after the greedy one (the SB3 baselines' sampled test always runs)
TestMode = Literal["dropout"]
STUDY_TEST_MODES = get_args(TestMode)
#: K = 8 is the stacked trainer's throughput sweet spot on this machine.
DEFAULT_STACK = 8
MAX_STACK = 64


def _listed(value: Any) -> Any:
    return [value] if isinstance(value, str) else value


def _once_each(values: list[Any]) -> list[Any]:
    # by the value as written: 1, 1.0 and true are three values (a set would see one)
    if len({json.dumps(v, sort_keys=True, default=str) for v in values}) != len(values):
        raise PydanticCustomError("not_unique", "lists a value twice")
    return values


#: ``seeds``: a count (seeds 0 .. count - 1) or the seeds themselves, each once
Seeds = Annotated[
    Annotated[int, Field(ge=1, le=1000), Tag("count")]
    | Annotated[
        list[Annotated[int, Field(ge=0)]], Field(min_length=1), AfterValidator(_once_each), Tag("list")
    ],
    Discriminator(lambda value: "list" if isinstance(value, list) else "count"),
    Field(description="a count (e.g. 3) or a list of non-negative integers"),
]
#: short names accepted in ``grid`` and ``settings``
PARAM_ALIASES = {"p": "guidance_p"}
#: settings a study may not vary per run (they define the algorithm)
FORBIDDEN_PARAMS = ("algo", "reward")
SETTING_NAMES = tuple(AgentConfig.__dataclass_fields__)


def _setting(key: str) -> str:
    name = PARAM_ALIASES.get(key, key)
    if name not in SETTING_NAMES:
        raise ValueError(
            f"unknown setting {key!r}; known settings are p (= guidance_p), {', '.join(SETTING_NAMES)}"
        )
    if name in FORBIDDEN_PARAMS:
        raise ValueError(
            f"{key!r} cannot be set here: it is fixed by the algorithm (list the algorithms under 'algos')"
        )
    return key


def _not_episodes(key: str) -> str:
    if key == "episodes":
        raise ValueError("episodes cannot be a grid parameter; write one study per budget")
    return key


#: ``settings``: agent settings by name (a key's problems come before its value's, as pydantic
#: checks each key before its value); ``p`` and ``guidance_p`` both is ``agents.study.config``'s
Settings = dict[Annotated[str, AfterValidator(_setting)], Any]
#: ``grid``: each setting's values, numbers, text or true/false, each once
Grid = dict[
    Annotated[str, AfterValidator(_setting), AfterValidator(_not_episodes)],
    Annotated[list[bool | int | float | str | None], Field(min_length=1), AfterValidator(_once_each)],
]


def Listed(kind: Any, what: str, **limits: Any) -> Any:
    """A list of ``kind``, or one ``kind`` alone; refused as "must be {what}"."""
    return Annotated[list[kind], BeforeValidator(_listed), Field(description=what, **limits)]


class AlgoSpec(BaseModel):
    """One entry of ``algos``: a name alone, or ``{algo: NAME, grid: ..., settings: ..., seeds: ...}``."""

    model_config = ConfigDict(strict=True, extra="forbid")
    algo: Literal[tuple(ALGORITHMS)] | None = None
    grid: Grid | None = None
    settings: Settings | None = None
    seeds: Seeds | None = None

    @model_validator(mode="before")
    @classmethod
    def _a_name_alone(cls, value: Any) -> Any:
        return {"algo": value} if isinstance(value, str) else value

    @model_validator(mode="after")
    def _named(self) -> "AlgoSpec":
        if self.algo is None:  # after the keys: `{algoo: ddqna}` is told as its unknown key
            raise ValueError(f"unknown algorithm None; use one of {', '.join(ALGORITHMS)}")
        return self


class StudyFile(BaseModel):
    """A study config's top level (the keys in the order ``agents.study.config`` explains them)."""

    # python-re: a pattern's \S is then what str.strip() keeps (Rust's regex has other whitespace)
    model_config = ConfigDict(strict=True, extra="forbid", regex_engine="python-re")
    format: Literal["ddqna-experiment/1"]
    name: Annotated[str, StringConstraints(pattern=r"\S")] | None = Field(None, description="text")
    description: str = Field("", description="text")
    mazes: Listed(
        Annotated[str, StringConstraints(pattern=r"\S")],
        "a non-empty list of maze files, e.g. [saves/mazes/paper/env-01.yaml]",
        min_length=1,
    )
    algos: Annotated[
        list[AlgoSpec],
        BeforeValidator(_listed),
        Field(min_length=1, description=f"a non-empty list of algorithms ({', '.join(ALGORITHMS)})"),
    ]
    seeds: Seeds | None = None
    episodes: int | None = Field(None, ge=1, le=1_000_000)
    test_episodes: Annotated[int, Field(ge=1, le=100_000)] = 100
    test_modes: Listed(TestMode, f"a list of test modes among {', '.join(STUDY_TEST_MODES)}") = []
    settings: Settings | None = None
    grid: Grid | None = None
    tables: Listed(Table, f"a list of report sections among {', '.join(TABLES)}") = ["algorithms"]
    stack: Annotated[int, Field(ge=1, le=MAX_STACK)] = DEFAULT_STACK
    protocol: Protocol = "independent"


_SEEDS = "must be a count (e.g. 3) or a list of non-negative integers, got {whole!r}"
_NAMES = "setting names must be text, got {value!r}"
_VALUES = "{key!r} must be a non-empty list of values, got {value!r}"
#: What to write for a missing key ("field 'mazes' is missing; ...")
MISSING = {
    "format": f"add `format: {EXPERIMENT_FORMAT}` as the first line",
    "mazes": "list the maze files, e.g. mazes: [saves/mazes/paper/env-01.yaml]",
    "algos": "list the algorithms, e.g. algos: [ddqna, ddqn]",
}
ENTRY = "{algo: NAME, grid: ..., settings: ...}"
#: The words of a problem below a field, by (field, pydantic's kind, depth below the field as
#: pydantic's place counts it: a union's member is a level, a mapping's key is its value's and
#: ``[key]``). ``{value}``: what was found; ``{key}``: the grid setting; ``{whole}``: the field's
#: value; ``{values}``: the grid setting's. A problem not listed is "must be" the field's description.
WORDS = {
    ("format", "literal_error", 0): f"is {{value!r}}; this program reads {EXPERIMENT_FORMAT!r}",
    ("mazes", "string_pattern_mismatch", 1): "entries must be file paths, got {value!r}",
    # an algos entry's algorithm is named by the entry: ``algos[2]: unknown algorithm 'x'``
    ("algo", "literal_error", 0): f"unknown algorithm {{value!r}}; use one of {', '.join(ALGORITHMS)}",
    ("seeds", "greater_than_equal", 1): "a seed count must be in [1, 1000], got {value}",
    ("seeds", "less_than_equal", 1): "a seed count must be in [1, 1000], got {value}",
    ("seeds", "not_unique", 1): "lists a seed twice",
    ("seeds", "int_type", 1): _SEEDS,  # neither a count nor a list
    ("seeds", "too_short", 1): _SEEDS,
    ("seeds", "int_type", 2): _SEEDS,
    ("seeds", "greater_than_equal", 2): _SEEDS,
    ("settings", "dict_type", 0): "must be a mapping of agent settings, e.g. {{max_steps: 500}}",
    ("settings", "string_type", 2): _NAMES,
    ("settings", "value_error", 2): "{text}",
    ("grid", "dict_type", 0): "must map settings to lists of values, e.g. {{p: [0.25, 0.5, 0.75]}}",
    ("grid", "string_type", 2): _NAMES,
    ("grid", "value_error", 2): "{text}",
    ("grid", "list_type", 1): _VALUES,
    ("grid", "too_short", 1): _VALUES,
    ("grid", "not_unique", 1): "{key!r} lists a value twice",
    ("grid", "bool_type", 3): "{key!r} values must be numbers, text or true/false, got {values!r}",
}


def refusal(path: Path, problem: Problem) -> AgentError:
    """The config's first problem as its one line."""
    loc, kind, value = problem.loc, problem.kind, problem.value
    if not loc:
        return AgentError(f"{path}: must be a mapping with at least 'mazes' and 'algos'")
    # a key below the top level is an algos entry's
    keys = list(AlgoSpec.model_fields if loc[:-1] else StudyFile.model_fields)
    if (text := key_problem(problem, keys, MISSING)) is not None:
        return AgentError(f"{path}: {text}")
    if loc[0] == "algos" and len(loc) == 2:
        text = problem.text if kind == "value_error" else f"must be an algorithm name or a mapping {ENTRY}"
        return AgentError(f"{path}: {spell(loc)}: {text}")
    cut = 3 if loc[0] == "algos" and len(loc) > 2 else 1  # the field: the top level's, or an algos entry's
    field, rest, model = loc[cut - 1], loc[cut:], AlgoSpec if cut == 3 else StudyFile
    text = WORDS.get((field, kind, len(rest)), "must be {allowed}, got {value!r}").format(
        value=value,
        key=rest[:1] and rest[0],
        whole=problem.at(cut),
        values=problem.at(cut + 1),
        text=problem.text,
        allowed=allowed(model.model_fields[field]),
    )
    return AgentError(f"{path}: {spell(loc[:2] if field == 'algo' else loc[:cut])}: {text}")
