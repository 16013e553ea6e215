"""infra.yamlsafe.read_yaml: the one reader of every YAML file a user hands the program.

Each refusal is one line that names the file and what to fix, and every loader built on it
(maze files, settings files, study configs, ``run.yaml``) turns it into its own error type:
never a traceback, also for a ``run.yaml`` nested deeper than Python's recursion limit.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from inprocess import run_main

from agents.errors import AgentError
from agents.learning.config import AgentConfig
from agents.runs.folder import read_run_family, read_run_started_from, read_run_yaml
from agents.study.config import load_study
from agents.study.plan import expand
from agents.study.resume import run_is_finished
from infra.yamlsafe import YamlFileError, read_yaml
from sim.maze import Maze, MazeError

#: deeper than the interpreter's recursion limit: PyYAML's composer recursed into a traceback
DEEP = "format: ddqna-run/1\nconfig: " + "[" * 5000 + "]" * 5000 + "\n"

TINY_STUDY = """\
format: ddqna-experiment/1
name: tiny
mazes: [{maze}]
algos: [ddqna]
seeds: 1
episodes: 3
test_episodes: 2
settings: {{max_steps: 30, hidden: 8, batch_size: 8, learning_starts: 8}}
"""


@pytest.mark.parametrize(
    ("content", "kind", "fragment"),
    [
        (b"a: [1, 2\n", "yaml", "line 2"),
        (b"a: 1\nb: \x00\n", "binary", "binary"),
        (b"a: \xff\n", "encoding", "not UTF-8"),
        (b"x" * 2000, "size", "larger than 1000 bytes"),
        (DEEP.encode(), "depth", "nested too deeply"),
    ],
)
def test_each_refusal_is_one_line_naming_the_file(tmp_path, content, kind, fragment):
    path = tmp_path / "input.yaml"
    path.write_bytes(content)
    with pytest.raises(YamlFileError) as caught:
        read_yaml(path, 1000 if kind == "size" else 1 << 20, "a test file")
    message = str(caught.value)
    assert caught.value.kind == kind
    assert message.startswith(f"{path}: ") and fragment in message and "\n" not in message, message


def test_a_missing_file_and_a_folder_are_named_as_such(tmp_path):
    with pytest.raises(YamlFileError, match="no such file") as caught:
        read_yaml(tmp_path / "nope.yaml", 100, "a test file")
    assert caught.value.kind == "missing"
    with pytest.raises(YamlFileError, match="is a folder, not a test file"):
        read_yaml(tmp_path, 100, "a test file")


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs named pipes")
def test_a_pipe_is_refused_without_waiting_for_a_writer(tmp_path):
    fifo = tmp_path / "pipe.yaml"
    os.mkfifo(fifo)
    with pytest.raises(YamlFileError, match="is a pipe"):
        read_yaml(fifo, 100, "a test file")


def test_every_loader_turns_deep_nesting_into_its_own_error(tmp_path):
    deep = tmp_path / "deep.yaml"
    deep.write_text(DEEP)
    with pytest.raises(MazeError, match="nested too deeply"):
        Maze.load(deep)
    with pytest.raises(AgentError, match="nested too deeply"):
        AgentConfig.from_yaml(deep)
    with pytest.raises(AgentError, match="nested too deeply"):
        load_study(deep)
    run = tmp_path / "run"
    run.mkdir()
    (run / "run.yaml").write_text(DEEP)
    for read in (read_run_yaml, read_run_family, read_run_started_from):
        with pytest.raises(AgentError, match="nested too deeply"):
            read(run)


def test_a_deeply_nested_run_yaml_in_a_study_is_an_unfinished_run(tmp_path):
    maze = Path(__file__).resolve().parent.parent / "saves" / "mazes" / "paper" / "env-01.yaml"
    config = tmp_path / "tiny.yaml"
    config.write_text(TINY_STUDY.format(maze=maze))
    out = tmp_path / "out"
    first = run_main("experiment", str(config), "--out", str(out), "--workers", "1", "--quiet")
    assert first.returncode == 0, first.stderr
    (run,) = expand(load_study(config), out)
    assert run_is_finished(run)
    (run.out_dir / "run.yaml").write_text(DEEP)
    assert not run_is_finished(run)
    report = run_main("experiment", str(config), "--out", str(out), "--report-only", "--quiet")
    assert report.returncode == 0, report.stderr
    assert "Traceback" not in report.stderr and "0 already finished" in report.stderr
    again = run_main("experiment", str(config), "--out", str(out), "--workers", "1", "--quiet")
    assert again.returncode == 0, again.stderr
    assert run_is_finished(run)


def test_every_loader_refuses_a_key_given_twice(tmp_path):
    """YAML keeps the second of two equal keys without a word; every file the program reads
    refuses it in one line naming the line and the key."""
    maze = Path(__file__).resolve().parent.parent / "saves" / "mazes" / "paper" / "env-01.yaml"
    twice = tmp_path / "twice.yaml"

    def refused(error, loader, text, line, key):
        twice.write_text(text)
        with pytest.raises(error) as caught:
            loader(twice)
        assert str(caught.value) == f"{twice}: line {line}: key {key!r} appears twice; keep one"

    refused(MazeError, Maze.load, maze.read_text().replace("name: env-01\n", "name: a\nname: b\n"), 3, "name")
    refused(AgentError, AgentConfig.from_yaml, "hidden: 8\ngamma: 0.9\nhidden: 16\n", 3, "hidden")
    study = TINY_STUDY.format(maze=maze).replace("seeds: 1\n", "seeds: 1\nepisodes: 5\n")
    refused(AgentError, load_study, study, 7, "episodes")
    nested = TINY_STUDY.format(maze=maze).replace("max_steps: 30,", "max_steps: 30, max_steps: 40,")
    refused(AgentError, load_study, nested, 8, "max_steps")
    run = tmp_path / "run"
    run.mkdir()
    (run / "run.yaml").write_text("format: ddqna-run/1\nalgo: ddqna\nalgo: ppo\n")
    with pytest.raises(AgentError, match="line 3: key 'algo' appears twice"):
        read_run_yaml(run)
    twice.write_text('"1": a\n"1": b\n')
    with pytest.raises(YamlFileError, match="line 2: key '1' appears twice") as caught:
        read_yaml(twice, 1000, "a test file")
    assert caught.value.kind == "duplicate"
    twice.write_text("1: a\n'1': b\nx: &m {k: 1}\ny: *m\n")  # an int and a text key differ; aliases are fine
    assert read_yaml(twice, 1000, "a test file").data == {1: "a", "1": "b", "x": {"k": 1}, "y": {"k": 1}}


def test_nesting_is_refused_past_the_limit_and_read_up_to_it():
    """The limit, not the interpreter's stack, decides: exactly MAX_YAML_DEPTH levels of
    collections read; one more is "nested too deeply" (flow and block nesting alike)."""
    from infra.yamlsafe import MAX_YAML_DEPTH, parse_yaml

    def block(levels: int) -> str:  # ``levels`` mappings, each the value of the one above
        return "".join(f"{'  ' * i}k{i}:\n" for i in range(levels)) + "  " * levels + "v\n"

    flow = "[" * (MAX_YAML_DEPTH - 1) + "1" + "]" * (MAX_YAML_DEPTH - 1)  # in a mapping: the limit
    assert parse_yaml(f"a: {flow}\n", "x.yaml")["a"] is not None
    with pytest.raises(YamlFileError, match="nested too deeply") as caught:
        parse_yaml(f"a: [{flow}]\n", "x.yaml")
    assert caught.value.kind == "depth"
    assert parse_yaml(block(MAX_YAML_DEPTH), "x.yaml")["k0"] is not None
    with pytest.raises(YamlFileError, match="nested too deeply"):
        parse_yaml(block(MAX_YAML_DEPTH + 1), "x.yaml")
