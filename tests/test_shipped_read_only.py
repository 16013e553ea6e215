"""The shipped folders (``saves/agents/``, ``saves/mazes/paper/``) are read-only to every command.

Before, ``train --resume saves/agents/seeing-10x10`` trained the 12 000-episode recipe into the
shipped folder (``--restart`` deleted its ``model.pt`` first), and ``test``, ``experiment`` and
``screenshot`` wrote there when ``--out`` named it. Now each is refused in one line, before
anything is made, with the way to train a copy. The commands run against a copy of the
shipped agent standing in for the real folders, so a failing test cannot touch them.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest
from inprocess import run_main
from test_cli_agents import ENV01

from agents.runs.shipped import SEEING_AGENT
from infra import confine

from conftest import ROOT


def test_the_real_shipped_folders_are_the_read_only_ones():
    folders = dict(confine.shipped_folders())
    assert folders[Path(os.path.realpath(ROOT / "saves" / "agents"))] == "agent"
    assert folders[Path(os.path.realpath(ROOT / "saves" / "mazes" / "paper"))] == "maze"
    with pytest.raises(confine.ShippedError, match="cp -r"):
        confine.check_path(SEEING_AGENT / "model.pt")


@pytest.fixture
def shipped(tmp_path, monkeypatch) -> Path:
    """A copy of the shipped agent under a stand-in ``saves/agents`` (and a stand-in paper maze
    folder), read-only as the real ones are."""
    agents = tmp_path / "saves" / "agents"
    shutil.copytree(SEEING_AGENT, agents / "seeing-10x10")
    mazes = tmp_path / "saves" / "mazes" / "paper"
    mazes.mkdir(parents=True)
    shutil.copy(ENV01, mazes / "env-01.yaml")
    monkeypatch.setattr(confine, "shipped_folders", lambda: ((agents, "agent"), (mazes, "maze")))
    return agents / "seeing-10x10"


def contents(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def refused(proc, hint: str = "cp -r") -> None:
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 2 and len(lines) == 1, proc.stderr
    assert "read-only" in lines[0] and hint in lines[0], lines[0]


@pytest.mark.parametrize(
    "argv",
    [
        ["train", "--resume", "{agent}", "--quiet"],
        ["train", "--resume", "{agent}", "--restart", "--quiet"],
        ["train", str(ENV01), "--episodes", "2", "--quiet", "--out", "{agent}"],
        ["train", str(ENV01), "--episodes", "2", "--quiet", "--out", "{agent}/sub"],
        ["test", "{agent}", "--episodes", "1", "--out", "{agent}"],
        ["test", "{agent}", "--episodes", "1", "--out", "{agent}/sub"],
        ["test", "astar-static", "--maze", str(ENV01), "--episodes", "1", "--out", "{agent}"],
        ["experiment", str(ROOT / "assets" / "experiments" / "smoke.yaml"), "--out", "{agent}/study"],
        ["screenshot", str(ENV01), "--out", "{agent}/view.png"],
    ],
    ids="resume restart train-out train-out-sub test-out test-sub planner experiment shot".split(),
)
def test_every_command_refuses_to_write_a_shipped_agent(argv, shipped):
    before = contents(shipped.parent)
    proc = run_main(*[a.replace("{agent}", str(shipped)) for a in argv])
    refused(proc)
    assert contents(shipped.parent) == before  # not even a .lock
    assert not (shipped / ".lock").exists() and not (shipped / "sub").exists()


def test_a_link_to_the_shipped_agent_is_refused_too(shipped, tmp_path):
    (tmp_path / "mine").symlink_to(shipped)
    refused(run_main("train", "--resume", str(tmp_path / "mine"), "--quiet"))
    assert not (shipped / ".lock").exists()


def test_a_copy_of_the_shipped_agent_is_an_ordinary_run_folder(shipped, tmp_path):
    mine = tmp_path / "my-agent"
    shutil.copytree(shipped, mine)
    proc = run_main("test", str(mine), "--episodes", "1")
    assert proc.returncode == 0, proc.stderr
    assert (mine / "test.json").is_file()


def test_the_shipped_mazes_are_read_only_to_generate(shipped):
    paper = shipped.parent.parent / "mazes" / "paper"
    before = contents(paper)
    refused(run_main("generate", "--out", str(paper / "env-01.yaml"), "--force"), "cp ")
    refused(run_main("generate", "--out", str(paper / "new.yaml")), "cp ")
    assert contents(paper) == before


def test_shipping_an_agent_still_writes_the_shipped_folder(shipped, monkeypatch):
    from agents.runs import shipped as shipping_module

    monkeypatch.setattr(shipping_module, "SHIPPED_DIR", shipped.parent)
    (shipped / "model.pt").write_bytes(b"old")
    target = shipping_module.ship(SEEING_AGENT)
    assert (target / "model.pt").read_bytes() == (SEEING_AGENT / "model.pt").read_bytes()
