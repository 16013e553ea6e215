"""The algorithm registry: every part of the program reads its algorithms from one table."""

from __future__ import annotations

import pytest

from agents.errors import AgentError
from agents.learning import algorithms
from agents.learning.algorithms import ALGORITHMS, algorithm, is_dqn, names, report_order
from agents.learning.config import AgentConfig


def test_each_algorithm_defaults_come_from_its_entry():
    for name, entry in ALGORITHMS.items():
        cfg = AgentConfig.for_algo(name)
        assert (cfg.algo, cfg.reward, cfg.guidance_p) == (name, entry.reward, entry.guidance_p)
        assert entry.family in algorithms.FAMILIES
        assert entry.label and entry.long_name and entry.menu_label and entry.steps_guess > 0
        assert bool(entry.explained) == (entry.family == "dqn")


def test_an_unknown_algorithm_is_refused_naming_the_known_ones():
    with pytest.raises(AgentError, match="unknown algo 'sarsa'; use one of ddqna, ddqn-star"):
        algorithm("sarsa")
    with pytest.raises(AgentError, match="unknown algo 'sarsa'"):
        AgentConfig.for_algo("sarsa")
    assert not is_dqn("sarsa") and not is_dqn("ppo") and is_dqn("ddqn")


def test_the_sb3_family_has_a_class_for_each_of_its_algorithms():
    from agents.baselines.sb3 import ALGOS

    assert set(ALGOS) == set(names("sb3"))


def test_report_order_puts_each_algorithm_before_its_variants_and_unknown_cells_last():
    cells = ["ppo", "zeta", "ddqna obs=onehot", "ddqn", "ddqna", "ddqna action_mask=true", "ddqn-star"]
    assert report_order(cells) == [
        "ddqna",
        "ddqna action_mask=true",
        "ddqna obs=onehot",
        "ddqn-star",
        "ddqn",
        "ppo",
        "zeta",
    ]


def test_the_paper_pairs_differ_by_the_one_thing_they_ablate():
    with_a, without_a = (algorithm(n) for n in algorithms.GUIDANCE_PAIR)
    assert with_a.guided and not without_a.guided and with_a.reward == without_a.reward == "shaped"
    shaped, standard = (algorithm(n) for n in algorithms.SHAPING_PAIR)
    assert (shaped.reward, standard.reward) == ("shaped", "standard") and not (
        shaped.guided or standard.guided
    )


def test_the_app_menu_and_names_follow_the_registry():
    from app.ui.wording import MENU_CHOICES, algo_name, algo_short, training_rate_label

    menu = [choice for choice, _ in MENU_CHOICES]
    assert menu[:2] == ["classroom", "paper"]
    assert menu[2:] == [n for n in names("dqn") if n != algorithms.PAPER_METHOD]
    for name, entry in ALGORITHMS.items():
        assert algo_name(name) == entry.long_name and algo_short(name) == entry.menu_label
        assert ("A*" in training_rate_label(name)) == entry.guided


# ---------------------------------------------------------------------------- the added algorithm: plain DQN


@pytest.mark.slow
def test_dqn_trains_from_the_command_line(tmp_path):
    import json

    from inprocess import run_main

    from conftest import ROOT

    maze = ROOT / "saves" / "mazes" / "paper" / "env-01.yaml"
    small = [
        "--set",
        "hidden=8",
        "--set",
        "batch_size=8",
        "--set",
        "learning_starts=8",
        "--set",
        "max_steps=30",
    ]
    out = tmp_path / "dqn"
    proc = run_main(
        "train", str(maze), "--algo", "dqn", "--episodes", "3", "--out", str(out), "--quiet",
        "--test-episodes", "2", "--eval-every", "0", *small,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    from agents.runs.folder import load_run

    run = load_run(out)
    assert (run.algo, run.config.reward, run.config.guidance_p) == ("dqn", "standard", 0.0)
    assert json.loads((out / "train.json").read_text())["updates"] > 0
    assert (out / "test.json").is_file()


def test_a_study_config_accepts_dqn_and_packs_it_as_a_stacked_dqn_job(tmp_path):
    from agents.study.config import load_study
    from agents.study.packing import pack
    from agents.study.plan import expand

    from conftest import ROOT

    maze = ROOT / "saves" / "mazes" / "paper" / "env-01.yaml"
    config = tmp_path / "study.yaml"
    config.write_text(
        f"format: ddqna-experiment/1\nmazes: [{maze}]\nalgos: [dqn, ddqn]\nseeds: 2\nepisodes: 5\n"
    )
    study = load_study(config)
    runs = expand(study, tmp_path / "out")
    assert sorted({r.algo for r in runs}) == ["ddqn", "dqn"]
    jobs = pack(runs)
    assert [j.kind for j in jobs] == ["dqn", "dqn"]  # one stack each: their targets differ
    assert {tuple(r.algo for r in j.runs) for j in jobs} == {("dqn", "dqn"), ("ddqn", "ddqn")}


def test_the_app_offers_dqn_and_its_controller_trains_and_saves_it(tmp_path):
    import yaml

    from agents.learning.presets import app_default
    from app.scenes.train.controller import TrainController
    from app.ui.wording import MENU_CHOICES, algo_name
    from sim.maze import Maze

    from conftest import ROOT

    assert ("dqn", "DQN") in MENU_CHOICES and "no Double" in algo_name("dqn")
    config = app_default("dqn", episodes=1, hidden=8, batch_size=8, learning_starts=8, max_steps=30)
    c = TrainController(
        Maze.load(ROOT / "saves" / "mazes" / "paper" / "env-01.yaml"), config=config, eval_every=0
    )
    assert not c.trainer.learner.double
    c.finish_episode()
    out = c.save_run(tmp_path)
    assert yaml.safe_load((out / "run.yaml").read_text())["algo"] == "dqn"


def test_a_name_that_is_not_text_is_no_algorithm(tmp_path):
    """A study config's ``algo: []`` (any YAML value) is refused in one line, not a TypeError of
    the registry's dict (found by the loader fuzzer)."""
    from agents.errors import AgentError
    from agents.learning.algorithms import is_dqn, known, label
    from agents.study.config import load_study

    from conftest import ROOT

    assert not known([]) and not is_dqn({"a": 1}) and label(3) == 3
    config = tmp_path / "study.yaml"
    maze = ROOT / "saves" / "mazes" / "paper" / "env-01.yaml"
    config.write_text(f"format: ddqna-experiment/1\nmazes: [{maze}]\nalgos: [{{algo: []}}]\n")
    with pytest.raises(AgentError, match=r"algos\[0\]: unknown algorithm \[\]"):
        load_study(config)
