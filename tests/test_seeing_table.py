"""``agents.study.seeing_table``: a recipe's seeds become one row (mean ± sd, each seed's goal
rate), planners come last, families in their order."""

from __future__ import annotations

import json

from agents.study.seeing_table import main, table


def write(folder, agent, family, goal_rate, ratio=1.5, median=1.2, over=0.1, episodes=100):
    (folder / agent).mkdir(parents=True, exist_ok=True)
    summary = {
        "episodes": episodes,
        "maze": f"random:{family}",
        "goal_rate": goal_rate,
        "path_ratio_mean": ratio,
        "path_ratio_median": median,
        "path_ratio_over_2": over,
    }
    (folder / agent / f"{family}.json").write_text(json.dumps(summary))


def test_seeds_are_one_row_and_planners_come_last(tmp_path):
    write(tmp_path, "astar-replan", "10x10", 0.96, ratio=1.23, median=1.0, over=0.058)
    write(tmp_path, "recipe-s0", "10x10", 0.90)
    write(tmp_path, "recipe-s1", "10x10", 0.80, ratio=2.5)
    write(tmp_path, "recipe-s0", "20x20", 0.70)
    text = table(tmp_path, {"recipe": "the recipe"})
    lines = text.splitlines()
    assert lines[0].startswith("**10x10**") and text.index("**10x10**") < text.index("**20x20**")
    rows = [line for line in lines if line.startswith("| the recipe") or line.startswith("| astar")]
    assert rows[0] == "| the recipe | 2 | 85.0 ± 7.1 (90.0, 80.0) | 2.00 ± 0.71 | 1.20 ± 0.00 | 10.0 ± 0.0 |"
    assert rows[1] == "| astar-replan | 1 | 96.0 | 1.23 | 1.00 | 5.8 |"
    assert rows[2] == "| the recipe | 1 | 70.0 | 1.50 | 1.20 | 10.0 |"  # 20x20: one seed, no sd


def test_the_command_writes_the_table(tmp_path):
    write(tmp_path / "in", "recipe-s0", "10x10", 0.5)
    assert main([str(tmp_path / "in"), "--out", str(tmp_path / "t.md"), "--label", "recipe=R"]) == 0
    assert "| R | 1 | 50.0 |" in (tmp_path / "t.md").read_text()


def test_a_label_without_equals_is_a_usage_error(tmp_path, capsys):
    import pytest

    write(tmp_path, "recipe-s0", "10x10", 0.5)
    with pytest.raises(SystemExit) as exit_info:
        main([str(tmp_path), "--label", "recipe"])
    assert exit_info.value.code == 2 and "RECIPE=TEXT" in capsys.readouterr().err


def test_labelled_recipes_come_first_in_the_labels_order(tmp_path):
    for agent in ("alpha-s0", "beta-s0", "gamma-s0", "astar-static"):
        write(tmp_path, agent, "10x10", 0.5)
    text = table(tmp_path, {"gamma": "G", "alpha": "A"})
    names = [
        line.split(" | ")[0][2:] for line in text.splitlines() if line.startswith("| ") and "---" not in line
    ]
    assert names == ["agent", "G", "A", "beta", "astar-static"]
