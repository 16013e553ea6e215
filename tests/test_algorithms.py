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
