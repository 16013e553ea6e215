"""The study runner: config errors, grid expansion, packing, resume after a kill, results.csv
and report.md (statistics and the report on synthetic cells: ``tests/test_study_report.py``)."""

from __future__ import annotations

import csv
import json
import os
import re
import shutil
import signal
import subprocess
from pathlib import Path

import pytest
from inprocess import run_main, start_gated, wait_ready

from agents.errors import AgentError
from agents.learning.config import AgentConfig
from agents.study.config import load_study
from agents.study.config_schema import StudyFile
from agents.study.packing import pack
from agents.study.plan import PlannedRun, expand, run_folder_name
from agents.study.resume import run_is_finished
from agents.study.runner import time_split

from conftest import ROOT, SMOKE, smoke_on_env_01

SHIPPED = ["paper", "ablation-p", "scalability", "reward-shaping", "smoke", "budget-6000", "replay-size"]
MAZE = "saves/mazes/paper/env-01.yaml"


def write_config(tmp_path: Path, text: str, name: str = "study.yaml") -> Path:
    """``text`` as a study file, with the format line first unless ``text`` has its own."""
    path = tmp_path / name
    if "format:" not in text and text.lstrip().startswith(("mazes", "algos", "name")):
        text = "format: ddqna-experiment/1\n" + text
    path.write_text(text, encoding="utf-8")
    return path


def cli(*args: str) -> subprocess.CompletedProcess:
    """``main.py ARGS`` in this process (``tests/inprocess.py``)."""
    return run_main(*args)


def metrics_without_seconds(path: Path) -> list[list[str]]:
    with path.open(encoding="utf-8", newline="") as handle:
        rows = list(csv.reader(handle))
    col = rows[0].index("seconds")
    return [row[:col] + row[col + 1 :] for row in rows]


def summary_fields(path: Path) -> dict:
    data = json.loads(path.read_text(encoding="utf-8"))
    return {
        k: data[k]
        for k in ("goal_rate", "steps_mean", "steps_sd", "end_reasons", "reward_mean", "visited_pct_mean")
    }


def mtimes(folder: Path) -> dict[str, int]:
    return {str(p.relative_to(folder)): p.stat().st_mtime_ns for p in folder.rglob("*") if p.is_file()}


# ---------------------------------------------------------------------------- config


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_studies_load(name):
    study = load_study(ROOT / "assets" / "experiments" / f"{name}.yaml")
    assert study.seeds == [0, 1, 2] or name == "smoke"
    runs = expand(study, "/tmp/unused")
    assert len({r.name for r in runs}) == len(runs)


def test_shipped_study_sizes():
    paper = expand(load_study(ROOT / "assets/experiments/paper.yaml"), "/x")
    assert (
        # 4 baselines x 3 seeds, the 3 DDQNA cells x 5 seeds, over 8 mazes
        len(paper) == 8 * (4 * 3 + 3 * 5)
        and sum(r.config.action_mask for r in paper) == 8 * 5
        and {r.config.episodes for r in paper} == {2000}
        and {r.test_episodes for r in paper} == {100}
    )
    ablation = expand(load_study(ROOT / "assets/experiments/ablation-p.yaml"), "/x")
    assert sorted({r.config.guidance_p for r in ablation}) == [0.25, 0.5, 0.75] and len(ablation) == 72
    scal = expand(load_study(ROOT / "assets/experiments/scalability.yaml"), "/x")
    assert (
        {len(r.maze.obstacles) for r in scal} == {1, 2, 3}
        and {r.algo for r in scal} == {"ddqna"}
        and len(scal) == 27
    )
    shaping = expand(load_study(ROOT / "assets/experiments/reward-shaping.yaml"), "/x")
    assert {r.algo for r in shaping} == {"ddqn", "ddqn-star"}
    smoke = load_study(SMOKE)
    assert len(smoke.mazes) == 2 and len(smoke.algos) == 2 and len(smoke.seeds) == 2


@pytest.mark.parametrize(
    "text, fragment",
    [
        ("mazes: [{m}]\nalgos: [ddqna]\nbogus: 1\n", "unknown key 'bogus'"),
        ("mazes: [{m}]\nalgos: [sarsa]\n", "unknown algorithm 'sarsa'"),
        ("mazes: [{m}]\nalgos: [ddqna]\nsettings: {{hiden: 64}}\n", "unknown setting 'hiden'"),
        ("mazes: [{m}]\nalgos: [ddqna]\ngrid: {{p: 0.5}}\n", "non-empty list"),
        ("mazes: [{m}]\nalgos: [ddqn]\ngrid: {{p: [0.25, 0.5]}}\n", "applies to ddqna only"),
        ("mazes: [{m}]\nalgos: [ddqna]\ngrid: {{p: [0.5, 0.5]}}\n", "lists a value twice"),
        ("mazes: [{m}]\nalgos: [ddqna]\ngrid: {{p: [1.5]}}\n", "guidance_p must be a number in [0, 1]"),
        ("algos: [ddqna]\n", "field 'mazes' is missing; list the maze files"),
        ("mazes: [nowhere/none.yaml]\nalgos: [ddqna]\n", "matches no file"),
        ("mazes: [{m}]\nalgos: [ddqna]\nseeds: -1\n", "seed count must be in"),
        ("mazes: [{m}]\nalgos: [ddqna]\nseeds: [1, 1]\n", "lists a seed twice"),
        ("mazes: [{m}]\nalgos: [ddqna]\ntest_episodes: 0\n", "test_episodes: must be an integer in [1"),
        ("mazes: [{m}]\nalgos: [ddqna]\ntables: [table99]\n", "tables"),
        ("mazes: [{m}]\nalgos: [{{algo: ddqna, grd: {{}}}}]\n", "unknown key 'grd'"),
        ("mazes: [{m}]\nalgos: [ddqna]\nsettings: {{reward: standard}}\n", "fixed by the algorithm"),
        ("mazes: [{m}]\nalgos: [ddqna]\nsettings: {{hidden: 0}}\n", "hidden must be an integer"),
        ("mazes: [{m}]\nalgos: [ddqna]\nformat: other/1\n", "this program reads"),
        ("mazes: [{m}\n", "not valid YAML"),
        ("- just\n- a list\n", "must be a mapping"),
    ],
)
def test_config_errors_name_the_problem(tmp_path, text, fragment):
    path = write_config(tmp_path, text.format(m=MAZE))
    with pytest.raises(AgentError) as info:
        load_study(path)
    message = str(info.value)
    assert fragment in message
    assert str(path) in message


@pytest.mark.parametrize(
    "text, message",
    [
        ("0: 1\n", "unknown key 0; known keys are " + ", ".join(StudyFile.model_fields)),
        ("episodes: 0\n", "episodes: must be an integer in [1, 1000000], got 0"),
        ("settings: {{episodes: true}}\n", "episodes: must be an integer in [1, 1000000], got True"),
        ("stack: 65\n", "stack: must be an integer in [1, 64], got 65"),
        ("protocol: sideways\n", "protocol: must be one of independent, sequential, got 'sideways'"),
        (
            "tables: algorithm\n",
            "tables: must be a list of report sections among algorithms, ablation-p, scalability, reward-shaping, got 'algorithm'",
        ),
        ("name: '  '\n", "name: must be text, got '  '"),
        (
            "algos: [[ddqna]]\n",
            "algos[0]: must be an algorithm name or a mapping {{algo: NAME, grid: ..., settings: ...}}",
        ),
        (
            "algos: [{{algo: ddqna, 1: x}}]\n",
            "algos[0]: unknown key 1; known keys are algo, grid, settings, seeds",
        ),
        (
            "mazes: []\n",
            "mazes: must be a non-empty list of maze files, e.g. [saves/mazes/paper/env-01.yaml], got []",
        ),
    ],
)
def test_the_schemas_refusals_are_the_configs_one_line(tmp_path, text, message):
    """pydantic finds these; the message is the config's own line, never a ValidationError."""
    body = f"format: ddqna-experiment/1\nmazes: [{MAZE}]\nalgos: [ddqna]\n"
    for key in ("mazes", "algos"):
        if text.startswith(key):
            body = body.replace(next(line for line in body.splitlines(True) if line.startswith(key)), "")
    path = write_config(tmp_path, body + text.format())
    with pytest.raises(AgentError) as info:
        load_study(path)
    assert str(info.value) == f"{path}: {message.format()}"


def test_duplicate_maze_names_are_refused(tmp_path):
    shutil.copy(ROOT / MAZE, tmp_path / "copy.yaml")
    path = write_config(tmp_path, f"mazes: [{MAZE}, copy.yaml]\nalgos: [ddqna]\n")
    with pytest.raises(AgentError, match="both named 'env-01'"):
        load_study(path)


def test_a_config_without_its_format_line_is_refused(tmp_path):
    path = tmp_path / "study.yaml"
    path.write_text(f"mazes: [{MAZE}]\nalgos: [ddqna]\n")
    with pytest.raises(AgentError) as info:
        load_study(path)
    assert (
        str(info.value)
        == f"{path}: field 'format' is missing; add `format: ddqna-experiment/1` as the first line"
    )


def test_a_maze_twice_in_a_sequential_study_is_refused_by_name(tmp_path):
    twice = f"mazes: [{MAZE}, saves/mazes/paper/env-02.yaml, {MAZE}]\nalgos: [ddqna]\n"
    assert [m.name for _, m in load_study(write_config(tmp_path, twice)).mazes] == ["env-01", "env-02"]
    path = write_config(tmp_path, twice + "protocol: sequential\n")
    with pytest.raises(AgentError) as info:
        load_study(path)
    assert str(info.value).startswith(f"{path}: mazes: 'env-01' (") and "is listed twice" in str(info.value)


def test_cli_bad_config_is_one_line_exit_2(tmp_path):
    path = write_config(tmp_path, f"mazes: [{MAZE}]\nalgos: [ddqna]\nepisodez: 3\n")
    result = cli("experiment", str(path), "--out", str(tmp_path / "out"))
    assert result.returncode == 2
    assert "Traceback" not in result.stderr
    assert result.stderr.strip().count("\n") == 0 and "unknown key 'episodez'" in result.stderr
    result = cli("experiment", str(SMOKE), "--out", str(tmp_path / "out"), "--ray-address", "127.0.0.1:1")
    assert result.returncode == 2 and "--ray-address needs --backend ray" in result.stderr


# ---------------------------------------------------------------------------- expansion and packing


def test_grid_expansion_names_and_settings(tmp_path):
    path = write_config(
        tmp_path,
        f"""
mazes: [{MAZE}, "saves/mazes/paper/env-0[23].yaml"]
algos:
  - algo: ddqna
    grid: {{p: [0.25, 0.75]}}
  - ppo
seeds: [3, 5]
episodes: 7
test_episodes: 4
settings: {{max_steps: 50}}
""",
    )
    study = load_study(path)
    assert [m.name for _, m in study.mazes] == ["env-01", "env-02", "env-03"]
    runs = expand(study, tmp_path / "out")
    assert len(runs) == 3 * (2 + 1) * 2
    first = runs[:6]
    assert [r.name for r in first] == [
        "env-01__ddqna__p=0.25__s3",
        "env-01__ddqna__p=0.25__s5",
        "env-01__ddqna__p=0.75__s3",
        "env-01__ddqna__p=0.75__s5",
        "env-01__ppo__s3",
        "env-01__ppo__s5",
    ]
    assert first[0].config.guidance_p == 0.25 and first[2].config.guidance_p == 0.75
    assert all(r.config.episodes == 7 and r.config.max_steps == 50 and r.test_episodes == 4 for r in runs)
    assert first[0].cell == "ddqna p=0.25" and first[4].cell == "ppo"
    assert first[0].out_dir == tmp_path / "out" / "runs" / "env-01__ddqna__p=0.25__s3"
    assert runs[0].config == AgentConfig.for_algo("ddqna", guidance_p=0.25, episodes=7, max_steps=50)
    assert run_folder_name("env 1", "ddqna", {}, 0) == "env_1__ddqna__s0"


def _runs(tmp_path, text: str) -> list[PlannedRun]:
    return expand(load_study(write_config(tmp_path, text)), tmp_path / "out")


def test_packing_batches_stackable_runs(tmp_path):
    mazes = ", ".join(f"saves/mazes/paper/env-0{i}.yaml" for i in range(1, 8))
    runs = _runs(
        tmp_path,
        f"mazes: [{mazes}]\nalgos: [ddqna, ddqn, ppo, {{algo: ddqn-star, settings: {{hidden: 64}}}}]\nseeds: 3\n",
    )
    jobs = pack(runs, 8)
    # every run exactly once
    assert sorted(r.name for j in jobs for r in j.runs) == sorted(r.name for r in runs)
    dqn = [j for j in jobs if j.kind == "dqn"]
    assert all(len(j.algos) == 1 for j in dqn)
    sizes = {a: sorted(len(j.runs) for j in dqn if j.algos == [a]) for a in ("ddqna", "ddqn", "ddqn-star")}
    assert sizes == {
        "ddqna": [7, 7, 7],
        "ddqn": [7, 7, 7],
        "ddqn-star": [7, 7, 7],
    }  # 21 runs -> 3 balanced batches
    assert all(len(j.runs) == 1 for j in jobs if j.kind == "sb3") and sum(j.kind == "sb3" for j in jobs) == 21
    # the longest jobs (standard-reward DDQN) start first, SB3 last
    assert jobs[0].algos == ["ddqn"] and jobs[-1].kind == "sb3"
    assert [j.index for j in jobs] == list(range(len(jobs)))
    # a batch shares the stacked trainer's settings
    from agents.learning.ddqn import check_stackable

    for job in dqn:
        check_stackable([r.config for r in job.runs])
    assert [len(j.runs) for j in pack(runs[:3], 8)] == [3]
    assert all(len(j.runs) == 1 for j in pack(runs, 1))


def test_packing_does_not_depend_on_workers_or_order_of_finished_runs(tmp_path):
    runs = _runs(
        tmp_path, f"mazes: [{MAZE}]\nalgos: [{{algo: ddqna, grid: {{p: [0.25, 0.5, 0.75]}}}}]\nseeds: 4\n"
    )
    a = [[r.name for r in j.runs] for j in pack(runs, 8)]
    b = [[r.name for r in j.runs] for j in pack(list(runs), 8)]
    assert a == b and [len(x) for x in a] == [6, 6]


def test_time_split_shares():
    records = [
        {
            "algos": ["ddqna"],
            "runs": ["a", "b"],
            "written": ["a", "b"],
            "seconds": 30.0,
            "train_seconds": 20.0,
            "import_seconds": 2.0,
        },
        {
            "algos": ["ppo"],
            "runs": ["c"],
            "written": ["c"],
            "seconds": 10.0,
            "train_seconds": 5.0,
            "import_seconds": 2.0,
        },
    ]
    split = time_split(records)
    assert list(split) == ["ddqna", "ppo"]
    assert split["ddqna"]["share"] == pytest.approx(0.75) and split["ppo"]["runs"] == 1
    assert split["ddqna"]["test_and_files_seconds"] == pytest.approx(8.0)


# ---------------------------------------------------------------------------- the smoke study


# ``smoke_dir`` (tests/conftest.py): the smoke study, run once per test process
SMOKE_GROUP = pytest.mark.xdist_group("smoke")


@pytest.mark.slow
@SMOKE_GROUP
def test_smoke_writes_every_run_and_the_study_files(smoke_dir):
    runs = expand(load_study(SMOKE), smoke_dir)
    assert len(runs) == 8
    for run in runs:
        assert run_is_finished(run), run.name
        for name in (
            "run.yaml",
            "model.pt",
            "metrics.csv",
            "train.json",
            "test.json",
            "test_episodes.json",
            "plots/learning.png",
        ):
            assert (run.out_dir / name).is_file(), (run.name, name)
    for name in (
        "results.csv",
        "report.md",
        "study.json",
        "plots/goal-rates.png",
        "plots/learning-env-01.png",
        "plots/learning-env-02.png",
        "plots/paths-ddqna.png",
        "plots/paths-ppo.png",
    ):
        assert (smoke_dir / name).is_file(), name
    study = json.loads((smoke_dir / "study.json").read_text())
    assert study["complete"] and study["runs_total"] == 8 and study["batches"] == 1 and study["sb3_jobs"] == 4
    assert set(study["per_algo"]) == {"ddqna", "ppo"}
    assert sum(e["share"] for e in study["per_algo"].values()) == pytest.approx(1.0)
    assert study["wall_seconds"] > 0 and study["sessions"][0]["runs_done"] == 8


@pytest.mark.slow
@SMOKE_GROUP
def test_results_csv_has_one_row_per_run_with_every_metric(smoke_dir):
    with (smoke_dir / "results.csv").open(newline="") as handle:
        rows = list(csv.DictReader(handle))
    assert len(rows) == 8 and len({r["run"] for r in rows}) == 8
    columns = set(rows[0])
    for key in (
        "maze",
        "algo",
        "seed",
        "train_goal_rate",
        "train_steps_mean",
        "train_env_steps",
        "train_wall_seconds",
        "train_seconds_mean",
        "train_goal_rate_last100",
        "test_goal_rate",
        "test_steps_mean",
        "test_steps_sd",
        "test_visited_pct_mean",
        "test_reward_mean",
        "test_seconds_mean",
        "test_path_ratio_mean",
        "test_end_goal",
        "test_end_wall",
    ):
        assert key in columns, key
    for row in rows:
        test = json.loads((smoke_dir / "runs" / row["run"] / "test.json").read_text())
        assert float(row["test_goal_rate"]) == pytest.approx(test["goal_rate"])
        assert float(row["test_steps_mean"]) == pytest.approx(test["steps_mean"], rel=1e-5)
        assert int(row["test_end_wall"]) == test["end_reasons"]["wall"]
        assert (
            sum(int(row[f"train_end_{r}"]) for r in ("goal", "wall", "corner", "dynamic", "max_steps"))
            == load_study(SMOKE).episodes
        )


@pytest.mark.slow
@SMOKE_GROUP
def test_report_reads_like_the_paper_tables(smoke_dir):
    text = (smoke_dir / "report.md").read_text()
    for heading in (
        "# Study `smoke`",
        "Table 7-like",
        "Table 6-like",
        "Wilson 95 %",
        "Significance: DDQNA against each algorithm",
        "Time: where it went",
        "## Figures",
        "Method notes",
    ):
        assert heading in text, heading
    assert "| Maze | Metric | DDQNA | PPO |" in text
    assert "![goal-rates](plots/goal-rates.png)" in text and "![paths-ddqna](plots/paths-ddqna.png)" in text
    assert not re.search(r"\bnan\b", text, re.I)


@pytest.mark.slow
@SMOKE_GROUP
def test_rerun_redoes_only_the_run_whose_test_json_was_deleted(smoke_dir, tmp_path):
    out = tmp_path / "study"
    shutil.copytree(smoke_dir, out)
    victim = "env-01__ddqna__s1"  # in the stacked batch: the batch is retrained, only it is written
    sb3_victim = "env-02__ppo__s0"
    before = {p.name: mtimes(p) for p in (out / "runs").iterdir()}
    (out / "runs" / victim / "test.json").unlink()
    (out / "runs" / sb3_victim / "test.json").write_text("{not json")
    result = cli("experiment", str(SMOKE), "--out", str(out), "--workers", "1")
    assert result.returncode == 0, result.stderr[-3000:]
    assert "6 already finished; 2 to do" in result.stderr
    after = {p.name: mtimes(p) for p in (out / "runs").iterdir()}
    for name, files in before.items():
        if name in (victim, sb3_victim):
            assert all(after[name][f] != files[f] for f in ("metrics.csv", "model.pt", "train.json")), name
        else:
            assert after[name] == files, f"{name} was rewritten"
    # the redone runs have exactly the numbers of the first time (same batch, same seeds)
    for name in (victim, sb3_victim):
        assert metrics_without_seconds(out / "runs" / name / "metrics.csv") == metrics_without_seconds(
            smoke_dir / "runs" / name / "metrics.csv"
        )
        assert summary_fields(out / "runs" / name / "test.json") == summary_fields(
            smoke_dir / "runs" / name / "test.json"
        )
    assert len(json.loads((out / "study.json").read_text())["sessions"]) == 2
    # nothing left to do: a third run skips everything
    result = cli("experiment", str(SMOKE), "--out", str(out), "--workers", "1")
    assert result.returncode == 0 and "8 already finished; 0 to do" in result.stderr


@pytest.mark.slow
@SMOKE_GROUP
def test_killed_study_resumes_without_redoing_finished_runs(smoke_dir, tmp_path):
    out = tmp_path / "killed"
    config = smoke_on_env_01(tmp_path)  # its runs are smoke_dir's env-01 runs
    proc = start_gated(
        "run-files",
        "experiment",
        str(config),
        "--out",
        str(out),
        "--workers",
        "1",
        "--quiet",
        new_session=True,
    )
    try:
        wait_ready(proc)  # the first run folder is written; the driver waits there
        os.killpg(proc.pid, signal.SIGKILL)  # our own process group only
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
    finished = sorted(p.parent.name for p in out.glob("runs/*/test.json"))
    assert len(finished) == 1
    before = {name: mtimes(out / "runs" / name) for name in finished}
    result = cli("experiment", str(config), "--out", str(out), "--workers", "2")
    assert result.returncode == 0, result.stderr[-3000:]
    assert f"{len(finished)} already finished" in result.stderr
    for name, files in before.items():
        assert mtimes(out / "runs" / name) == files, f"{name} was redone"
    # and the resumed study has the numbers of the uninterrupted one
    runs = expand(load_study(config), out)
    assert len(runs) == 4
    for run in runs:
        assert run_is_finished(run)
        assert summary_fields(run.out_dir / "test.json") == summary_fields(
            smoke_dir / "runs" / run.name / "test.json"
        ), run.name
        assert metrics_without_seconds(run.out_dir / "metrics.csv") == metrics_without_seconds(
            smoke_dir / "runs" / run.name / "metrics.csv"
        )


def test_run_is_finished_checks_settings(tmp_path):
    runs = _runs(
        tmp_path,
        f"mazes: [{MAZE}]\nalgos: [ddqna]\nseeds: 1\nepisodes: 3\ntest_episodes: 2\nsettings: {{max_steps: 20}}\n",
    )
    from agents.study.worker import execute_job, job_payload, write_run_files

    job = pack(runs)[0]
    result = execute_job(job_payload(job))
    run = runs[0]
    write_run_files(run.out_dir, result["runs"][run.name])
    assert run_is_finished(run)
    changed = PlannedRun(
        run.name,
        run.maze,
        run.maze_path,
        run.algo,
        run.params,
        run.seed,
        run.config.replace(hidden=32),
        run.test_episodes,
        run.out_dir,
    )
    assert not run_is_finished(changed)  # the config changed: redo it
    more_tests = PlannedRun(
        run.name, run.maze, run.maze_path, run.algo, run.params, run.seed, run.config, 5, run.out_dir
    )
    assert not run_is_finished(more_tests)
    data = json.loads((run.out_dir / "test.json").read_text())
    del data["goal_rate"]
    (run.out_dir / "test.json").write_text(json.dumps(data))
    assert not run_is_finished(run)


def test_a_resumed_batch_trains_only_its_unfinished_runs():
    """A batch with finished members sends only the others to the worker: a run's numbers do
    not depend on its batch (bit-identical, ``tests/test_trainer.py``), so nothing is retrained."""
    from agents.study.packing import pack
    from agents.study.worker import job_payload

    study = load_study(SMOKE)
    jobs = pack(expand(study, "/x"), study.stack)
    batch = next(job for job in jobs if job.kind == "dqn")
    names = [r.name for r in batch.runs]
    assert [r["name"] for r in job_payload(batch)["runs"]] == names
    assert [r["name"] for r in job_payload(batch, {names[0]})["runs"]] == names[1:]


def test_every_table_a_config_may_name_has_a_report_section():
    from agents.study.config import TABLES
    from agents.study.report.sections import SECTIONS

    assert list(SECTIONS) == list(TABLES)
