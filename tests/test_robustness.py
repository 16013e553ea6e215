"""The red-team faults that are not about signals or a full disk: the folder lock, leftover
temporary files, runs with no checkpoint, inputs that are not regular files, hostile maze
names, the memory estimate, damaged checkpoints and the smaller ones (a run stopped during
its final test, ``test DIR``'s seed, long waypoint lists)."""

from __future__ import annotations

import copy
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
import torch
from inprocess import run_main
from test_cli_agents import ENV01, SMALL, assert_one_line_error
from test_interrupts import same_run

from agents.errors import AgentError
from agents.learning.checkpoint import load_checkpoint, save_checkpoint, trainer_state
from agents.learning.config import AgentConfig
from agents.learning.memory import check_training_memory, training_bytes
from agents.learning.trainer import Trainer
from agents.runs.folder import run_name
from agents.runs.lock import FolderLock
from infra.fileio import remove_stale_temps
from infra.names import printable, safe_component
from infra.tensorfile import load_weights
from sim.maze import Maze, MazeError

from conftest import ROOT

TINY = ["--algo", "ddqna", "--episodes", "12", "--seed", "1", "--quiet", "--test-episodes", "0", *SMALL]


# ---------------------------------------------------------------------------- the lock


def test_a_locked_folder_is_refused_by_train_test_and_experiment(tmp_path):
    out = tmp_path / "run"
    study = tmp_path / "study.yaml"
    study.write_text(
        f"format: ddqna-experiment/1\nmazes: [{ENV01}]\nalgos: [ddqna]\nseeds: 1\nepisodes: 2\ntest_episodes: 1\n"
    )
    with FolderLock(out):
        for args in (
            ["train", ENV01, "--out", str(out), *TINY],
            ["train", "--resume", str(out)],
            ["test", "astar-static", "--maze", ENV01, "--out", str(out)],
            ["experiment", str(study), "--out", str(out)],
        ):
            proc = run_main(*args)  # flock conflicts between two open files of one process too
            if args[1] == "--resume":  # not a run yet: refused for that before the lock is tried
                assert_one_line_error(proc, "not a run folder")
                continue
            assert_one_line_error(proc, f"in use by process {os.getpid()}")
    assert not (out / "run.yaml").exists()


@pytest.mark.slow
def test_two_trains_started_together_on_one_folder(tmp_path):
    out = tmp_path / "run"
    procs = [
        subprocess.Popen(
            [sys.executable, str(ROOT / "main.py"), "train", ENV01, "--out", str(out), *TINY],
            cwd=ROOT,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        for _ in range(2)
    ]
    results = [(p.wait(timeout=300), p.stderr.read()) for p in procs]
    codes = sorted(code for code, _ in results)
    assert codes == [0, 2], results
    refused = next(err for code, err in results if code == 2).strip()
    assert ("in use by process" in refused or "already holds a run" in refused) and len(
        refused.splitlines()
    ) == 1


def test_stale_temporary_files_are_removed_when_the_lock_is_taken(tmp_path):
    run = tmp_path / "run"
    (run / "checkpoint").mkdir(parents=True)
    (run / "plots").mkdir()
    stale = [
        run / "checkpoint" / ".checkpoint.pt.k2j4h5l6.tmp",
        run / ".metrics.csv.abc_1234.tmp",
        run / "plots" / ".learning.png.zz99zz99.tmp",
    ]
    kept = [run / "metrics.csv", run / ".hidden", run / "notes.tmp", run / ".x.tmp"]
    for path in stale + kept:
        path.write_text("x")
    with FolderLock(run) as lock:
        assert sorted(lock.removed) == sorted(stale)
    assert all(p.exists() for p in kept) and not any(p.exists() for p in stale)
    assert remove_stale_temps(run) == []


# ---------------------------------------------------------------------------- runs without a checkpoint


def test_a_run_stopped_before_its_first_checkpoint_can_be_resumed(tmp_path):
    from agents.runs.jobs import RunSpec, write_run_header

    out = tmp_path / "run"
    config = AgentConfig.for_algo("ddqna", episodes=12, hidden=16, batch_size=16, learning_starts=16)
    write_run_header(RunSpec(maze=Maze.load(ENV01), config=config, seed=1, out_dir=out, test_episodes=0))
    (out / "checkpoint").mkdir()
    (out / "checkpoint" / ".checkpoint.pt.abcd1234.tmp").write_bytes(
        b"half"
    )  # what a kill during a write leaves
    assert_one_line_error(
        run_main("train", ENV01, "--out", str(out), *TINY), f"continue it with --resume {out}"
    )
    proc = run_main("train", "--resume", str(out), "--quiet", "--test-episodes", "0")
    assert proc.returncode == 0 and "from episode 0" in proc.stdout, proc.stderr
    assert not list(out.rglob("*.tmp"))
    straight = tmp_path / "straight"
    assert run_main("train", ENV01, "--out", str(straight), *TINY).returncode == 0
    assert same_run(out, straight)


def test_a_run_stopped_during_its_final_test_is_tested_on_resume_with_its_seed(tmp_path):
    out = tmp_path / "run"
    assert (
        run_main(
            "train",
            ENV01,
            "--out",
            str(out),
            "--algo",
            "ddqna",
            "--episodes",
            "8",
            "--seed",
            "3",
            "--quiet",
            "--test-episodes",
            "4",
            *SMALL,
        ).returncode
        == 0
    )
    first = json.loads((out / "test.json").read_text())
    (out / "test.json").unlink()  # as if killed while testing
    proc = run_main("train", "--resume", str(out), "--quiet")
    assert proc.returncode == 0, proc.stderr
    again = json.loads((out / "test.json").read_text())
    assert (
        again["seed"] == 3
        and again["episodes"] == 4
        and {k: v for k, v in again.items() if k != "seconds_mean"}
        == {k: v for k, v in first.items() if k != "seconds_mean"}
    )
    assert_one_line_error(run_main("train", "--resume", str(out)), "already finished")
    assert run_main("test", str(out), "--episodes", "2").returncode == 0
    assert json.loads((out / "test.json").read_text())["seed"] == 3  # the run's seed, not 0


# ---------------------------------------------------------------------------- inputs that are not regular files


def test_a_pipe_as_config_is_refused_not_waited_on(tmp_path):
    fifo = tmp_path / "config.yaml"
    os.mkfifo(fifo)
    # nothing ever writes to the pipe: a loader that waited on it would never return
    proc = run_main("train", ENV01, "--config", str(fifo), "--out", str(tmp_path / "r"))
    assert_one_line_error(proc, "is a pipe")
    assert not (tmp_path / "r").exists()


def test_weights_that_are_a_pipe_a_device_or_nan_are_named_for_what_they_are(tmp_path):
    fifo = tmp_path / "fifo.pt"
    os.mkfifo(fifo)
    with pytest.raises(AgentError, match="is a pipe, not a weights file"):
        load_weights(fifo)
    zero = tmp_path / "zero.pt"
    zero.symlink_to("/dev/zero")
    with pytest.raises(AgentError, match="is a device, not a weights file"):
        load_weights(zero)
    with pytest.raises(AgentError, match="missing"):
        load_weights(tmp_path / "none.pt")
    nan = tmp_path / "nan.pt"
    torch.save({"layers.0.weight": torch.tensor([[1.0, float("nan")]])}, nan)
    with pytest.raises(AgentError, match="NaN or infinite"):
        load_weights(nan)


def test_inputs_of_the_other_loaders_must_be_regular_files(tmp_path):
    from agents.runs.folder import read_run_yaml
    from agents.study.config import load_study

    fifo = tmp_path / "x.yaml"
    os.mkfifo(fifo)
    with pytest.raises(AgentError, match="is a pipe"):
        AgentConfig.from_yaml(fifo)
    with pytest.raises(AgentError, match="is a pipe"):
        load_study(fifo)
    run = tmp_path / "run"
    run.mkdir()
    os.mkfifo(run / "run.yaml")
    with pytest.raises(AgentError, match="is a pipe"):
        read_run_yaml(run)
    with pytest.raises(AgentError, match="is a file, not a run folder"):
        read_run_yaml(fifo)


# ---------------------------------------------------------------------------- names


@pytest.mark.parametrize(
    "name", ["../../../x/ESCAPED", "a/b/c", "..", ".", "", "/etc", "\x1b[31mred\x1b[0m", "é" * 200]
)
def test_run_names_are_one_safe_component(name):
    folder = run_name(name, "ddqna", 0)
    assert "/" not in folder and "\\" not in folder and not folder.startswith(".") and folder.isprintable()
    assert (Path("saves/runs") / folder).parent == Path("saves/runs")
    assert len(safe_component(name)) <= 80


def test_a_hostile_maze_name_stays_in_saves_runs_and_prints_escaped(tmp_path, monkeypatch):
    maze = tmp_path / "evil.yaml"
    maze.write_text(
        'format: ddqna-maze/1\nname: "../../../x/\\e[2J\\e[31mESCAPED"\ngrid: ["S..", ".#.", "..G"]\n'
    )
    monkeypatch.chdir(tmp_path)  # the default run folder is saves/runs/ under the working folder
    proc = run_main("train", str(maze), *TINY[:-6], "--test-episodes", "2", *SMALL)
    assert proc.returncode == 0, proc.stderr
    runs = list((tmp_path / "saves" / "runs").iterdir())
    assert (
        len(runs) == 1
        and runs[0].name.startswith("x_2J_31mESCAPED__ddqna__1__")
        and (runs[0] / "model.pt").is_file()
    )
    assert not (tmp_path.parent / "x").exists()
    proc = run_main("test", str(runs[0]), "--episodes", "1")
    assert "\x1b" not in proc.stdout + proc.stderr and "\\x1b[2J" in proc.stdout, proc.stdout
    assert printable("a\x1bb\nc") == "a\\x1bb\\nc"


# ---------------------------------------------------------------------------- memory


def test_the_memory_estimate_refuses_what_cannot_fit(monkeypatch):
    huge = AgentConfig.for_algo("ddqna", hidden=4096, batch_size=65536)
    parts = training_bytes(huge)
    assert parts["batch"] > 30e9 and parts["network"] > 0.5e9  # 32 floats x 4096 units x 65536 samples
    with pytest.raises(AgentError, match=r"needs about [\d.]+ GB .* the bound is"):
        check_training_memory([huge])
    default = AgentConfig.for_algo("ddqna")
    assert training_bytes(default)["total"] < 10e6 and check_training_memory([default] * 8) > 0
    monkeypatch.setenv("DDQNA_MAX_TRAIN_BYTES", "1000")
    with pytest.raises(AgentError, match="DDQNA_MAX_TRAIN_BYTES"):
        check_training_memory([default])


def test_train_refuses_settings_that_exhaust_memory_before_starting(tmp_path):
    out = tmp_path / "run"
    proc = run_main(
        "train", ENV01, "--out", str(out), "--set", "hidden=4096", "--set", "batch_size=65536", "--quiet"
    )
    assert_one_line_error(proc, "GB")
    assert not out.exists()


# ---------------------------------------------------------------------------- damaged checkpoints


@pytest.fixture(scope="module")
def checkpointed(tmp_path_factory):
    """(maze, config, folder) with a checkpoint of a 20-episode run after episode 10."""
    maze = Maze.load(ENV01)
    config = AgentConfig.for_algo("ddqna", episodes=20, hidden=16, batch_size=16, learning_starts=16)
    trainer = Trainer.single(maze, config, 1)
    while trainer.runs[0].episode < 10:
        trainer.step()
    folder = tmp_path_factory.mktemp("ckpt")
    save_checkpoint(trainer, folder)
    return maze, config, folder


def _meta_edit(change):
    def edit(data, meta):
        change(meta["runs"][0])

    return edit


def _nan_weights(data, meta):
    data["learner"]["params"][0][0, 0, 0] = float("nan")


WALL = [int(v) for v in next(zip(*Maze.load(ENV01).walls.nonzero()))]
SMALLER = Maze.from_text('format: ddqna-maze/1\nname: env-01\ngrid: ["S..", ".O.", "..G"]\n')

#: name -> (damage to (data, meta), maze or None for env-01, config changes, fragment of the message)
DAMAGE = {
    "episode -5": (_meta_edit(lambda r: r.update(episode=-5)), None, {}, "episode: -5 is outside 0..20"),
    "run.yaml episodes lowered below the checkpoint's": (
        lambda d, m: None,
        None,
        {"episodes": 5},
        "is outside 0..5",
    ),
    "NaN weights": (_nan_weights, None, {}, "NaN or infinite"),
    "maze swapped for a smaller one": (lambda d, m: None, SMALLER, {}, "is not a cell of the 3x3 maze"),
    "agent off the grid": (
        _meta_edit(lambda r: r["env"].update(agent=[40, 2])),
        None,
        {},
        "agent: [40, 2] is not a cell",
    ),
    "agent on a wall": (_meta_edit(lambda r: r["env"].update(agent=WALL)), None, {}, "is a wall"),
    "history not a list": (_meta_edit(lambda r: r.update(history="x")), None, {}, "history: must be a list"),
    "epsilon a string": (
        _meta_edit(lambda r: r.update(epsilon="0.5")),
        None,
        {},
        "epsilon: must be a number",
    ),
    "obs of the wrong length": (
        _meta_edit(lambda r: r.update(obs=[0.0] * 5)),
        None,
        {},
        "obs: must be 2 finite numbers",
    ),
    "episode in progress has ended": (
        _meta_edit(lambda r: r["env"].update(done=True)),
        None,
        {},
        "has ended",
    ),
}


@pytest.mark.parametrize("name", list(DAMAGE))
def test_a_damaged_checkpoint_is_refused_before_use(checkpointed, tmp_path, name):
    maze, config, folder = checkpointed
    damage, other_maze, changes, fragment = DAMAGE[name]
    data = torch.load(folder / "checkpoint.pt", weights_only=True)
    meta = json.loads(data["meta"])
    damage(data, meta)
    data["meta"] = json.dumps(meta)
    torch.save(data, tmp_path / "checkpoint.pt")
    trainer = Trainer.single(other_maze or maze, config.replace(**changes), 1)
    before = copy.deepcopy(trainer_state(trainer)["meta"])
    with pytest.raises(AgentError, match=fragment.replace("[", r"\[").replace("]", r"\]")):
        load_checkpoint(trainer, tmp_path)
    assert trainer_state(trainer)["meta"] == before  # refused before anything changed


def test_an_intact_checkpoint_still_loads(checkpointed):
    maze, config, folder = checkpointed
    trainer = Trainer.single(maze, config, 1)
    load_checkpoint(trainer, folder)
    assert trainer.runs[0].episode == 10


# ---------------------------------------------------------------------------- smaller ones


def test_a_long_waypoint_list_gets_the_right_message():
    """A plainly long list is not an alias bomb (a limit of 100 keeps the test fast)."""
    import yaml

    from infra.yamlsafe import expansion_problem

    long_list = "waypoints: [" + ", ".join(["[0, 1]"] * 40) + "]\n"
    problem = expansion_problem(yaml.compose(long_list, Loader=yaml.SafeLoader), limit=100)
    assert "alias" not in problem.problem and "more than 100 values" in problem.problem
    bomb = "a: &a [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\nb: [*a, *a, *a, *a, *a, *a, *a, *a, *a, *a, *a]\n"
    assert "aliases" in expansion_problem(yaml.compose(bomb, Loader=yaml.SafeLoader), limit=100).problem
    waypoints = ", ".join(["[0, 1]"] * 4097)
    text = f'format: ddqna-maze/1\nname: m\ngrid: ["S..", ".O.", "..G"]\ndynamic_obstacles: [{{cell: [1, 1], motion: patrol, waypoints: [{waypoints}]}}]\n'
    with pytest.raises(MazeError, match="4097 waypoints; a patrol has at most 4096"):
        Maze.from_text(text)
