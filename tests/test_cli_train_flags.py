"""The ``train`` command's flags: what the parser (which must not load numpy) states about the
agent settings and the run's tests is what the code that trains uses."""

from __future__ import annotations

import argparse
import dataclasses

from agents.learning.config import AgentConfig
from agents.learning.periodic_eval import EVAL_EPISODES, EVAL_EVERY
from agents.runs.jobs import RunSpec
from app.commands import train
from sim.observations import OBSERVATIONS


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser()
    train.add_arguments(p)
    return p


def _action(dest: str) -> argparse.Action:
    return next(a for a in _parser()._actions if a.dest == dest)


def test_the_parsers_copies_of_the_defaults_are_the_trainers():
    spec_default = next(f.default for f in dataclasses.fields(RunSpec) if f.name == "test_episodes")
    assert train.TESTING_DEFAULTS == {
        "test_episodes": spec_default,
        "eval_every": EVAL_EVERY,
        "eval_episodes": EVAL_EPISODES,
    }
    assert train.EPISODES == AgentConfig().episodes
    assert tuple(_action("obs").choices) == OBSERVATIONS


def test_the_help_states_those_defaults():
    assert f"default {AgentConfig().episodes})" in _action("episodes").help
    assert f"default {EVAL_EVERY};" in _action("eval_every").help
    assert f"default {EVAL_EPISODES};" in _action("eval_episodes").help
    assert "(default 100; 0: none;" in _action("test_episodes").help
