"""The study config's schema (``ddqna-experiment/1``, see ``agents.study.config``).

``StudyFile`` and ``AlgoSpec`` state the config's shape for pydantic: the keys (unknown ones
refused), the format line, the ranges of the counts, the report sections, test modes and
protocols; a single name where a list is expected is a list of one. What needs the rest of the
program stays code in ``agents.study.config``: the maze files and globs, the algorithm
registry, the seeds, the agent settings and the grid (each value made into an ``AgentConfig``).
Every problem is one ``AgentError`` line, ``FILE: FIELD: what is wrong and what to write``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any, Literal, get_args

from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, field_validator, model_validator

from agents.errors import AgentError
from agents.learning.algorithms import ALGORITHMS
from infra.schema import Problem, allowed, spell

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


def Listed(kind: Any, what: str, **limits: Any) -> Any:
    """A list of ``kind``, or one ``kind`` alone; refused as "must be {what}"."""
    return Annotated[list[kind], BeforeValidator(_listed), Field(description=what, **limits)]


class AlgoSpec(BaseModel):
    """One entry of ``algos``: a name alone, or ``{algo: NAME, grid: ..., settings: ..., seeds: ...}``."""

    model_config = ConfigDict(strict=True, extra="forbid")
    algo: Any = None
    grid: Any = None
    settings: Any = None
    seeds: Any = None

    @model_validator(mode="before")
    @classmethod
    def _a_name_alone(cls, value: Any) -> Any:
        return {"algo": value} if isinstance(value, str) else value


class StudyFile(BaseModel):
    """A study config's top level (the keys in the order ``agents.study.config`` explains them)."""

    model_config = ConfigDict(strict=True, extra="forbid")
    format: Literal["ddqna-experiment/1"]
    name: str | None = Field(None, description="text")
    description: str = Field("", description="text")
    mazes: Listed(str, "a non-empty list of maze files, e.g. [saves/mazes/paper/env-01.yaml]", min_length=1)
    algos: Annotated[
        list[AlgoSpec],
        BeforeValidator(_listed),
        Field(min_length=1, description=f"a non-empty list of algorithms ({', '.join(ALGORITHMS)})"),
    ]
    seeds: Any = None
    episodes: int | None = Field(None, ge=1, le=1_000_000)
    test_episodes: Annotated[int, Field(ge=1, le=100_000)] = 100
    test_modes: Listed(TestMode, f"a list of test modes among {', '.join(STUDY_TEST_MODES)}") = []
    settings: Any = None
    grid: Any = None
    tables: Listed(Table, f"a list of report sections among {', '.join(TABLES)}") = ["algorithms"]
    stack: Annotated[int, Field(ge=1, le=MAX_STACK)] = DEFAULT_STACK
    protocol: Protocol = "independent"

    @field_validator("name")
    @classmethod
    def _not_blank(cls, value: str | None) -> str | None:
        if value is not None and not value.strip():
            raise ValueError(f"must be text, got {value!r}")
        return value


def refusal(path: Path, problem: Problem) -> AgentError:
    """The config's first problem as its one line."""
    loc, kind, value = problem.loc, problem.kind, problem.value
    if kind not in ("model_type", "missing", "extra_forbidden"):  # a list entry's own problem is its list's
        while loc and isinstance(loc[-1], int):
            loc = loc[:-1]
    where, name = spell(loc), loc[-1] if loc else ""
    if not loc:
        return AgentError(f"{path}: must be a mapping with at least 'mazes' and 'algos'")
    if kind == "missing":
        hint = f"is missing; add `format: {EXPERIMENT_FORMAT}` as the first line"
        return AgentError(f"{path}: format: {hint}" if name == "format" else f"{path}: {name!r} is missing")
    if kind == "extra_forbidden":
        keys = ", ".join(AlgoSpec.model_fields if len(loc) > 1 else StudyFile.model_fields)
        parent = spell(loc[:-1])
        return AgentError(
            f"{path}: {parent + ': ' if parent else ''}unknown key {name!r}; known keys are {keys}"
        )
    if where == "format":
        return AgentError(f"{path}: format: is {value!r}; this program reads {EXPERIMENT_FORMAT!r}")
    if isinstance(name, int):
        return AgentError(
            f"{path}: {where}: must be an algorithm name or a mapping {{algo: NAME, grid: ..., settings: ...}}"
        )
    if kind == "value_error":
        return AgentError(f"{path}: {where}: {problem.text}")
    return AgentError(f"{path}: {where}: must be {allowed(StudyFile.model_fields[name])}, got {value!r}")
