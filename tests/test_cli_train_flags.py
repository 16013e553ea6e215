"""The ``train`` command's flags take their defaults and choices from where the trainer takes
them (``AgentConfig``, ``sim.options``); that the parser loads no numpy to do so is
``tests/test_layers.py``'s."""

from __future__ import annotations

import argparse
import dataclasses

from agents.learning.config import EVAL_EPISODES, EVAL_EVERY, AgentConfig
from agents.learning.periodic_eval import PeriodicEvaluator
from agents.runs.jobs import RunSpec
from app.commands import train
from sim.observations import OBSERVATIONS


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser()
    train.add_arguments(p)
    return p


def _action(dest: str) -> argparse.Action:
    return next(a for a in _parser()._actions if a.dest == dest)


def _default(cls, name: str):
    return next(f.default for f in dataclasses.fields(cls) if f.name == name)


def test_the_parsers_defaults_are_the_trainers():
    assert train.TESTING_DEFAULTS == {
        "test_episodes": _default(RunSpec, "test_episodes"),
        "eval_every": EVAL_EVERY,
        "eval_episodes": EVAL_EPISODES,
    }
    evaluator = PeriodicEvaluator.__init__.__kwdefaults__
    assert (evaluator["every"], evaluator["episodes"]) == (EVAL_EVERY, EVAL_EPISODES)
    assert train.EPISODES == AgentConfig().episodes
    assert tuple(_action("obs").choices) == OBSERVATIONS


def test_the_help_states_those_defaults():
    assert f"default {AgentConfig().episodes})" in _action("episodes").help
    assert f"default {EVAL_EVERY};" in _action("eval_every").help
    assert f"default {EVAL_EPISODES};" in _action("eval_episodes").help
    assert f"(default {_default(RunSpec, 'test_episodes')}; 0: none;" in _action("test_episodes").help
    assert f"(default: {AgentConfig().obs};" in _action("obs").help
