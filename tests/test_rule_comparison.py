"""agents.study.rule_comparison: the Table 6 numbers are read back from a report as written."""

from __future__ import annotations

from agents.study.rule_comparison import comparison_markdown, read_table6

from conftest import ROOT

COLLIDE_REPORT = ROOT / "docs" / "results" / "collide" / "paper-report.md"


def test_reads_every_algorithm_and_metric_of_the_collide_report():
    table = read_table6(COLLIDE_REPORT.read_text(encoding="utf-8"))
    assert len(table) == 8 * 5 * 3  # mazes x algorithms x (goal, steps, visited)
    # env-01: "| Visited cells (%) | 9.51 ± 0.23 (2.86) | ..." and DDQNA's training goal rate 47.0
    assert table[("env-01", "a2c", "visited")] == 9.51 and table[("env-01", "ddqna", "goal")] == 47.0


def test_a_report_compared_with_itself_has_equal_gaps(tmp_path):
    text = comparison_markdown(COLLIDE_REPORT, COLLIDE_REPORT)
    stay, collide = [line for line in text.splitlines() if line.startswith(("| stay |", "| collide |"))]
    assert stay.split("|")[2:] == collide.split("|")[2:]
    assert "| env-08 | ddqna | 58.8 |" in text  # the paper's Table 6 value beside ours
