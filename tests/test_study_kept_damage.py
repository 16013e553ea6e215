"""A study's kept job folders and chain links are a cache, checked by content: whatever is
wrong with them is one line naming the file, that job or stage is trained again from its
start, and the study ends with exactly the numbers of one that was never stopped.

One small sequential study (env-01 then env-02, DDQNA, two seeds: job 0 is the first maze,
job 1 the second) is run straight through once, and once stopped in the middle of job 1 (its
checkpoint kept in ``jobs/job-1``); each test damages a copy and runs the study again
(``run_study``: what ``experiment`` runs before its report, which costs seconds and checks
nothing here; docs/results/red-team.md tried the same damage with the command itself).
"""

from __future__ import annotations

import csv
import json
import pickle
import shutil
import signal
from pathlib import Path

import pytest
import torch

from conftest import ROOT

STUDY = """format: ddqna-experiment/1
name: kept
mazes: [{first}, {second}]
algos: [ddqna]
seeds: 2
protocol: sequential
episodes: 12
test_episodes: 2
settings: {{max_steps: 30, hidden: 16, batch_size: 16, learning_starts: 16}}
"""
MAZES = ROOT / "saves" / "mazes" / "paper"
STAGE_TWO = "jobs/job-1"
CHECKPOINT = f"{STAGE_TWO}/checkpoint/checkpoint.pt"


def write_study(folder: Path, first: str = "env-01") -> Path:
    """The study config, its first maze ``first``."""
    path = folder / f"kept-{first}.yaml"
    path.write_text(STUDY.format(first=MAZES / f"{first}.yaml", second=MAZES / "env-02.yaml"))
    return path


def study_run(config: Path, out: Path) -> list[str]:
    """The study's runs and jobs (``run_study``, one worker, in this process: what
    ``experiment`` does before its report); returns the lines it logged."""
    from agents.study.config import load_study
    from agents.study.runner import run_study

    lines: list[str] = []
    outcome = run_study(load_study(config), out, workers=1, progress=False, log=lines.append)
    assert not outcome.failures, outcome.failures
    return lines


def stopped_in_stage_two(config: Path, out: Path, monkeypatch) -> None:
    """Run the study and stop it (as Ctrl+C does) after 150 steps of its second job."""
    from agents.learning.trainer import Trainer
    from agents.runs import interrupts

    real_init, real_step = Trainer.__init__, Trainer.step
    count = {"trainers": 0, "steps": 0}

    def init(self, *args, **kwargs):
        count["trainers"] += 1
        count["steps"] = 0
        real_init(self, *args, **kwargs)

    def step(self, *args, **kwargs):
        count["steps"] += 1
        if count["trainers"] == 2 and count["steps"] == 150:
            interrupts._pending.append(signal.SIGINT)  # what the deferred handler records
        return real_step(self, *args, **kwargs)

    with monkeypatch.context() as patch:
        patch.setattr(Trainer, "__init__", init)
        patch.setattr(Trainer, "step", step)
        with pytest.raises(interrupts.Interrupted):
            study_run(config, out)
    assert (out / CHECKPOINT).is_file()


def numbers(out: Path) -> dict[str, tuple]:
    """Every run's weights (bytes), metrics and test results, without wall-clock times."""
    found = {}
    for run in sorted((out / "runs").iterdir()):
        with open(run / "metrics.csv", newline="") as handle:
            metrics = [{k: v for k, v in row.items() if k != "seconds"} for row in csv.DictReader(handle)]
        test = {k: v for k, v in json.loads((run / "test.json").read_text()).items() if "seconds" not in k}
        found[run.name] = ((run / "model.pt").read_bytes(), metrics, test)
    return found


def notices(stderr: str, logged: list[str]) -> list[str]:
    """What a re-run said besides its opening line: the worker's lines and the driver's."""
    said = stderr.splitlines() + logged
    return [line for line in said if line.strip() and not line.startswith("kept: ")]


@pytest.fixture(scope="module")
def studies(tmp_path_factory):
    """(config, the straight study, the study stopped in job 1, the other study stopped in job 1)."""
    folder = tmp_path_factory.mktemp("kept")
    config = write_study(folder)
    straight = folder / "straight"
    study_run(config, straight)
    with pytest.MonkeyPatch.context() as monkeypatch:
        stopped_in_stage_two(config, folder / "stopped", monkeypatch)
        stopped_in_stage_two(write_study(folder, "env-03"), folder / "other", monkeypatch)
    return config, straight, folder / "stopped", folder / "other"


def _edit_meta(path: Path, edit, keep_digest: bool = True) -> None:
    data = torch.load(path, weights_only=True)
    meta = json.loads(data["meta"])
    edit(meta, data)
    data["meta"] = json.dumps(meta)
    if not keep_digest:  # as written before digests were recorded: the content checks alone
        data.pop("digest", None)
    torch.save(data, path)


class _Payload:
    def __reduce__(self):
        return (print, ("code ran",))


def _flip_bit(meta, _data):
    state = meta["runs"][0]["rng"]["state"]
    state["state"] ^= 1


DAMAGE = {
    "truncated": lambda p: p.write_bytes(p.read_bytes()[: p.stat().st_size // 2]),
    "random bytes": lambda p: p.write_bytes(bytes(range(256)) * 20),
    "empty": lambda p: p.write_bytes(b""),
    "pickle with __reduce__": lambda p: p.write_bytes(pickle.dumps(_Payload())),
    "NaN weights, no digest": lambda p: _edit_meta(
        p, lambda m, d: d["learner"]["params"][0].fill_(float("nan")), keep_digest=False
    ),
    "an episode count": lambda p: _edit_meta(
        p, lambda m, d: m["runs"][0].update(episode=m["runs"][0]["episode"] + 1)
    ),
    "fingerprints reversed, no digest": lambda p: _edit_meta(
        p, lambda m, d: m["fingerprints"].reverse(), keep_digest=False
    ),
    "two runs swapped, no digest": lambda p: _edit_meta(
        p, lambda m, d: m["runs"].reverse(), keep_digest=False
    ),
    "epsilon 0.0123": lambda p: _edit_meta(p, lambda m, d: m["runs"][1].update(epsilon=0.0123)),
    "a generator bit flipped": lambda p: _edit_meta(p, _flip_bit),
}
FAST = ("truncated",)  # one of each kind runs in a quick pass; the rest are slow


def _rerun_matches(config: Path, out: Path, straight: Path, names: str, capsys) -> str:
    """Run the study again; it must end with the straight run's numbers after one line naming ``names``."""
    capsys.readouterr()
    logged = study_run(config, out)
    said = capsys.readouterr()
    lines = notices(said.err, logged)
    assert len(lines) == 1 and names in lines[0], lines
    assert "Traceback" not in said.err and "code ran" not in said.out
    assert numbers(out) == numbers(straight)
    return lines[0]


@pytest.mark.parametrize(
    "damage", [pytest.param(k, marks=() if k in FAST else pytest.mark.slow) for k in DAMAGE]
)
def test_a_damaged_kept_checkpoint_is_one_line_and_the_job_trains_again(studies, tmp_path, damage, capsys):
    config, straight, stopped, _other = studies
    out = tmp_path / "study"
    shutil.copytree(stopped, out)
    DAMAGE[damage](out / CHECKPOINT)
    line = _rerun_matches(config, out, straight, str(out / CHECKPOINT), capsys)
    assert line.endswith("the job trains again from its start")


@pytest.mark.slow
@pytest.mark.parametrize("damage", ["job.json nested 200000 deep", "jobs/job-1 a file"])
def test_a_damaged_kept_job_folder_is_one_line_and_the_job_trains_again(studies, tmp_path, damage, capsys):
    config, straight, stopped, _other = studies
    out = tmp_path / "study"
    shutil.copytree(stopped, out)
    if damage.startswith("job.json"):
        (out / STAGE_TWO / "job.json").write_text("[" * 200_000 + "]" * 200_000)
        named = out / STAGE_TWO / "job.json"
    else:
        shutil.rmtree(out / STAGE_TWO)
        (out / STAGE_TWO).write_text("not a folder")
        named = out / STAGE_TWO
    _rerun_matches(config, out, straight, str(named), capsys)


@pytest.mark.slow
@pytest.mark.parametrize("what", ["the job folder", "its checkpoint alone"])
def test_the_same_job_of_another_study_is_not_continued(studies, tmp_path, what, capsys):
    """The other study's first maze differs: its stage-two job has the same runs, maze,
    settings and seeds, and another start (what it carried from env-03)."""
    config, straight, stopped, other = studies
    out = tmp_path / "study"
    shutil.copytree(stopped, out)
    if what == "the job folder":
        shutil.rmtree(out / STAGE_TWO)
        shutil.copytree(other / STAGE_TWO, out / STAGE_TWO)
        named = out / STAGE_TWO / "job.json"
    else:
        shutil.copyfile(other / CHECKPOINT, out / CHECKPOINT)
        named = out / CHECKPOINT
    _rerun_matches(config, out, straight, str(named), capsys)


@pytest.mark.parametrize("damage", ["deleted", pytest.param("two seeds swapped", marks=pytest.mark.slow)])
def test_a_finished_stage_whose_carry_is_gone_or_foreign_trains_again(studies, tmp_path, damage):
    config, straight, _stopped, _other = studies
    out = tmp_path / "study"
    shutil.copytree(straight, out)
    first, second = (out / "runs" / f"env-01__ddqna__s{seed}" / "carry.pt" for seed in (0, 1))
    if damage == "deleted":
        first.unlink()
        expected = 1
    else:
        data = first.read_bytes()
        first.write_bytes(second.read_bytes())
        second.write_bytes(data)
        expected = 2  # each seed's run says its own carry.pt is not the one it wrote
    lines = notices("", study_run(config, out))
    assert len(lines) == expected and all("carry.pt" in line and "trains again" in line for line in lines), (
        lines
    )
    assert str(first.parent) in lines[0]
    assert numbers(out) == numbers(straight)
