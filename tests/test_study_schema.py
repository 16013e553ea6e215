"""The study config's schema states the seeds, the settings and the grid; its refusals are the
config's one line, in the words the hand-written checks used."""

from __future__ import annotations

import pytest

from agents.errors import AgentError
from agents.study.config import load_study

MAZE = "saves/mazes/paper/env-01.yaml"
HEAD = f"format: ddqna-experiment/1\nmazes: [{MAZE}]\nalgos: [ddqna]\n"


def refusal(tmp_path, text: str) -> str:
    """The config's one line for ``HEAD`` with ``text`` (a ``mazes:`` or ``algos:`` line
    replaces the head's)."""
    path = tmp_path / "study.yaml"
    head = "".join(line for line in HEAD.splitlines(True) if line.split(":")[0] != text.split(":")[0])
    path.write_text(head + text)
    with pytest.raises(AgentError) as info:
        load_study(path)
    message = str(info.value)
    assert message.startswith(f"{path}: ") and "\n" not in message
    return message.removeprefix(f"{path}: ")


@pytest.mark.parametrize(
    "text, message",
    [
        ("seeds: 0\n", "seeds: a seed count must be in [1, 1000], got 0"),
        ("seeds: 1001\n", "seeds: a seed count must be in [1, 1000], got 1001"),
        ("seeds: [2, 0, 2]\n", "seeds: lists a seed twice"),
        ("seeds: true\n", "seeds: must be a count (e.g. 3) or a list of non-negative integers, got True"),
        ("seeds: []\n", "seeds: must be a count (e.g. 3) or a list of non-negative integers, got []"),
        (
            "seeds: [1, -1]\n",
            "seeds: must be a count (e.g. 3) or a list of non-negative integers, got [1, -1]",
        ),
        (
            "seeds: [1, x]\n",
            "seeds: must be a count (e.g. 3) or a list of non-negative integers, got [1, 'x']",
        ),
        ("settings: [1]\n", "settings: must be a mapping of agent settings, e.g. {max_steps: 500}"),
        ("settings: {1: 2}\n", "settings: setting names must be text, got 1"),
        ("grid: 3\n", "grid: must map settings to lists of values, e.g. {p: [0.25, 0.5, 0.75]}"),
        ("grid: {p: []}\n", "grid: 'p' must be a non-empty list of values, got []"),
        (
            "grid: {p: [0.5, {a: 1}]}\n",
            "grid: 'p' values must be numbers, text or true/false, got [0.5, {'a': 1}]",
        ),
        ("grid: {hidden: [1, 1.0, true, 1]}\n", "grid: 'hidden' lists a value twice"),
        ("grid: {p: [0.5], guidance_p: [0.25]}\n", "grid: 'guidance_p' is given twice (p is guidance_p)"),
        # a key's problem is told before its value's, as the hand-written checks did
        ("grid: {episodes: 5}\n", "grid: episodes cannot be a grid parameter; write one study per budget"),
        (
            "grid: {reward: x}\n",
            "grid: 'reward' cannot be set here: it is fixed by the algorithm (list the algorithms under 'algos')",
        ),
        (
            "settings: {hiden: 64}\n",
            "settings: unknown setting 'hiden'; known settings are p (= guidance_p), algo,",
        ),
        (
            "algos: [{algo: ddqna, seeds: [3, 3], grid: {p: [0.5]}}]\n",
            "algos[0].seeds: lists a seed twice",
        ),
        (
            "algos: [{algo: ddqna, grid: {p: 0.5}}]\n",
            "algos[0].grid: 'p' must be a non-empty list of values, got 0.5",
        ),
        ("algos: [ddqna, sarsa]\n", "algos[1]: unknown algorithm 'sarsa'; use one of ddqna,"),
        ("algos: [{algo: [], grid: 3}]\n", "algos[0]: unknown algorithm []; use one of ddqna,"),
        ("algos: [{grid: {p: [0.5]}}]\n", "algos[0]: unknown algorithm None; use one of ddqna,"),
        # a mistyped key is told as such, not as the algorithm it hides
        (
            "algos: [{algoo: ddqna}]\n",
            "algos[0]: unknown key 'algoo'; known keys are algo, grid, settings, seeds",
        ),
        ("mazes: [' ']\n", "mazes: entries must be file paths, got ' '"),
    ],
)
def test_the_schema_refuses_in_the_configs_words(tmp_path, text, message):
    found = refusal(tmp_path, text)
    assert found.startswith(message) if message.endswith(",") else found == message


def test_the_seeds_and_the_grid_values_come_through_as_written(tmp_path):
    path = tmp_path / "study.yaml"
    path.write_text(
        HEAD.replace("algos: [ddqna]\n", "")
        + "algos: [ddqna, {algo: ddqna, seeds: [4, 2], grid: {hidden: [16, 32]}}]\nseeds: 2\n"
        + "grid: {p: [0.25, 0.5]}\nname: ' x '\n"
    )
    study = load_study(path)
    assert study.seeds == [0, 1] and study.algos[1].seeds == [4, 2] and study.name == "x"
    assert study.algos[0].grid == {"guidance_p": [0.25, 0.5]}
    assert study.algos[1].grid == {"hidden": [16, 32], "guidance_p": [0.25, 0.5]}
