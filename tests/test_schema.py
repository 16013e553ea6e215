"""infra.schema: pydantic's first error as a Problem (where, what), and a field's words."""

from __future__ import annotations

from typing import Annotated, Literal

import pytest
from pydantic import BaseModel, ConfigDict, Field

from infra.schema import Problem, allowed, checked, spell


class Inner(BaseModel):
    model_config = ConfigDict(strict=True, extra="forbid")
    cells: list[int] = []


class Outer(BaseModel):
    model_config = ConfigDict(strict=True, extra="forbid")
    count: Annotated[int, Field(ge=1, le=4096)] = 1
    rate: Annotated[float, Field(ge=0.0, lt=1.0)] = 0.5
    step: float | None = Field(None, gt=0.0, le=2.5)
    flag: bool = False
    mode: Literal["a", "b"] = "a"
    items: list[Inner] = []


class Refused(ValueError):
    pass


def first(data) -> Problem:
    with pytest.raises(Refused) as caught:
        checked(Outer, data, lambda problem: Refused(problem))
    return caught.value.args[0]


def test_the_first_problem_names_its_place_as_the_files_spell_it():
    problem = first({"items": [{}, {"cells": [1, "x"]}]})
    assert (problem.where, problem.field, problem.kind, problem.value) == (
        "items[1].cells[1]",
        "cells",
        "int_type",
        "x",
    )
    assert spell(()) == "" and spell(("a", 0, 2, "b")) == "a[0][2].b"
    assert first({1: 2}).kind == "extra_forbidden"  # a key that is not text is no known key
    assert first({"bogus": 2}).loc == ("bogus",)
    assert checked(Outer, {"count": 7}, Refused).count == 7


def test_a_fields_words_come_from_its_type_and_bounds():
    fields = Outer.model_fields
    assert allowed(fields["count"]) == "an integer in [1, 4096]"
    assert allowed(fields["rate"]) == "a number in [0, 1)"
    assert allowed(fields["step"]) == "a number in (0, 2.5]"
    assert allowed(fields["flag"]) == "true or false"
    assert allowed(fields["mode"]) == "one of a, b"


def test_a_problem_finds_the_input_it_is_in_past_pydantics_own_labels():
    # a union's member names ("int", "list[...]") are pydantic's places, not the data's
    class Union_(BaseModel):
        model_config = ConfigDict(strict=True)
        seeds: int | list[Annotated[int, Field(ge=0)]]

    with pytest.raises(Refused) as caught:
        checked(Union_, {"seeds": [3, -1]}, lambda problem: Refused(problem))
    problem = caught.value.args[0]
    assert problem.loc[0] == "seeds" and problem.at(1) == [3, -1] and problem.at(len(problem.loc)) == [3, -1]
    assert first({"items": [{}, {"cells": [1, "x"]}]}).at(3) == [1, "x"]
