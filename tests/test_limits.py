"""Resource bounds: refused up front, with the limit named.

Maze sizes outside 3..64 rows and columns, maze files over 1 MiB, episode counts, step
limits, replay sizes, network sizes and test sizes that would not fit in memory: each is
refused before any work starts — exit 2 and one stderr line naming the number — and the
same limits hold in-process (``AgentConfig``, ``Maze``, ``check_test_size``).
"""

from __future__ import annotations

import numpy as np
import pytest
from test_cli_agents import assert_one_line_error, main_py

from agents.errors import AgentError
from agents.learning.config import MAX_EPISODES, MAX_REPLAY_SIZE, MAX_STEPS_LIMIT, AgentConfig
from agents.runs.evaluate import MAX_TEST_EPISODES, MAX_TEST_STEPS, check_test_size
from sim.constants import MAX_MAZE_FILE_BYTES, MAX_SIZE, MIN_SIZE
from sim.maze import Maze, MazeError

from conftest import ROOT

ENV01 = str(ROOT / "saves" / "mazes" / "paper" / "env-01.yaml")


def maze_text(rows: int, cols: int) -> str:
    """An open rows x cols maze file, S top-left and G bottom-right."""
    grid = [["."] * cols for _ in range(rows)]
    grid[0][0], grid[rows - 1][cols - 1] = "S", "G"
    return "format: ddqna-maze/1\ngrid:\n" + "".join(f'  - "{"".join(r)}"\n' for r in grid)


# ---------------------------------------------------------------------------- in-process


@pytest.mark.parametrize("rows,cols", [(MAX_SIZE, MAX_SIZE), (MIN_SIZE, MIN_SIZE), (MIN_SIZE, MAX_SIZE)])
def test_maze_sizes_at_the_limits_load(rows, cols):
    assert Maze.from_text(maze_text(rows, cols)).shape == (rows, cols)


@pytest.mark.parametrize("rows,cols", [(65, 65), (65, 10), (10, 65), (2, 10), (10, 2), (200, 200)])
def test_maze_sizes_beyond_the_limits_are_refused(rows, cols):
    with pytest.raises(MazeError) as info:
        Maze.from_text(maze_text(rows, cols))
    assert f"{rows}x{cols}" in str(info.value) and f"between {MIN_SIZE} and {MAX_SIZE}" in str(info.value)


def test_maze_built_in_code_is_held_to_the_same_limit():
    walls = np.zeros((65, 65), dtype=bool)
    with pytest.raises(MazeError, match="65x65.*between 3 and 64"):
        Maze(walls, (0, 0), (64, 64)).validate()


def test_maze_file_over_one_mib_is_refused_before_parsing(tmp_path):
    big = tmp_path / "big.yaml"
    big.write_bytes(maze_text(10, 10).encode() + b"#" * MAX_MAZE_FILE_BYTES)
    with pytest.raises(MazeError, match=str(MAX_MAZE_FILE_BYTES)):
        Maze.load(big)


@pytest.mark.parametrize(
    "name,limit",
    [
        ("episodes", MAX_EPISODES),
        ("max_steps", MAX_STEPS_LIMIT),
        ("replay_size", MAX_REPLAY_SIZE),
        ("hidden", 4096),
        ("batch_size", 65_536),
    ],
)
def test_agent_config_limits(name, limit):
    assert getattr(AgentConfig.for_algo("ddqna", **{name: limit}), name) == limit
    for bad in (limit + 1, 10 * limit, 0, -1):
        with pytest.raises(AgentError) as info:
            AgentConfig.for_algo("ddqna", **{name: bad})
        assert name in str(info.value) and f"{limit}]" in str(info.value) and str(bad) in str(info.value)
    with pytest.raises(AgentError, match=str(limit)):  # a run.yaml's config is held to the same limits
        AgentConfig.from_dict({**AgentConfig().to_dict(), name: limit + 1}, source="run.yaml: config")


def test_replay_limit_is_about_a_gigabyte():
    """The replay bound is what its comment says: 2M transitions of local observations ~ 1.3 GB."""
    from sim.env import local_observation_size

    per_transition = 2 * local_observation_size() * 4 + 8 + 4 + 4  # obs, next_obs, action, reward, terminated
    assert 0.5e9 < MAX_REPLAY_SIZE * per_transition < 1.5e9


def test_check_test_size():
    check_test_size(100, 1000)
    check_test_size(MAX_TEST_STEPS // 1000, 1000)
    with pytest.raises(AgentError, match=str(MAX_TEST_STEPS)):
        check_test_size(MAX_TEST_STEPS // 1000 + 1, 1000)
    with pytest.raises(AgentError, match=str(MAX_TEST_EPISODES)):
        check_test_size(MAX_TEST_EPISODES + 1, 1, record_paths=False)
    check_test_size(
        MAX_TEST_EPISODES, 1000, record_paths=False
    )  # without paths only the episode count counts


# ---------------------------------------------------------------------------- commands


def test_plan_refuses_a_65x65_maze_and_takes_a_64x64_one(tmp_path):
    big = tmp_path / "big.yaml"
    big.write_text(maze_text(65, 65))
    assert_one_line_error(main_py("plan", str(big)), "between 3 and 64")
    assert "65x65" in main_py("plan", str(big)).stderr
    ok = tmp_path / "ok.yaml"
    ok.write_text(maze_text(64, 64))
    proc = main_py("plan", str(ok))
    assert proc.returncode == 0, proc.stderr
    flat = tmp_path / "flat.yaml"
    flat.write_text(maze_text(2, 10))
    assert_one_line_error(main_py("plan", str(flat)), "2x10")


def test_generate_refuses_sizes_beyond_the_limit(tmp_path):
    for rows, cols in ((65, 10), (10, 65), (2, 10)):
        out = tmp_path / f"g{rows}x{cols}.yaml"
        assert_one_line_error(
            main_py("generate", "--rows", str(rows), "--cols", str(cols), "--out", str(out)),
            "between 3 and 64",
        )
        assert not out.exists()


@pytest.mark.parametrize(
    "args,limit",
    [
        (["--episodes", "2000000"], "1000000"),
        (["--set", "max_steps=1000000"], "100000"),
        (["--set", "replay_size=100000000"], "2000000"),
        (["--set", "hidden=100000"], "4096"),
        (["--test-episodes", "2000000", "--episodes", "1"], "1000000"),
        (["--test-episodes", "6000", "--episodes", "1"], "5000000"),  # 6000 x max_steps 1000 steps of paths
    ],
)
def test_train_refuses_oversized_settings_up_front(tmp_path, args, limit):
    out = tmp_path / "run"
    proc = main_py("train", ENV01, "--out", str(out), "--quiet", *args)
    assert_one_line_error(proc, limit)
    assert not out.exists(), "refused only after starting: the run folder was written"


def test_train_refuses_a_65x65_maze(tmp_path):
    big = tmp_path / "big.yaml"
    big.write_text(maze_text(65, 65))
    assert_one_line_error(
        main_py("train", str(big), "--out", str(tmp_path / "run"), "--quiet"), "between 3 and 64"
    )


def test_test_refuses_oversized_test(tmp_path):
    proc = main_py(
        "test", "astar-static", "--maze", ENV01, "--episodes", "6000", "--out", str(tmp_path / "p")
    )
    assert_one_line_error(proc, str(MAX_TEST_STEPS))
    assert not (tmp_path / "p").exists()


def test_a_pipe_is_not_opened_as_a_maze(tmp_path):
    """Opening a FIFO would block forever; the loader refuses it first."""
    import os

    from sim.maze import Maze, MazeError

    fifo = tmp_path / "maze.yaml"
    os.mkfifo(fifo)
    with pytest.raises(MazeError, match="pipe"):
        Maze.load(fifo)


def test_config_file_size_is_bounded(tmp_path):
    from agents.errors import AgentError
    from agents.learning.config import MAX_CONFIG_BYTES, AgentConfig

    big = tmp_path / "big.yaml"
    big.write_text("#" * (MAX_CONFIG_BYTES + 10))
    with pytest.raises(AgentError, match="larger than"):
        AgentConfig.from_yaml(big)


def test_replay_memory_bound_follows_the_observation_size():
    """A wide local view makes each transition larger: the replay is bounded in bytes too."""
    from agents.learning.config import MAX_REPLAY_BYTES, replay_bytes_per_transition

    wide = AgentConfig.for_algo("ddqna", obs="local", local_view=21)
    assert wide.replay_size * replay_bytes_per_transition(wide) < MAX_REPLAY_BYTES  # the default size fits
    with pytest.raises(AgentError, match="GB"):
        AgentConfig.for_algo("ddqna", obs="local", local_view=21, replay_size=MAX_REPLAY_SIZE)
    AgentConfig.for_algo("ddqna", obs="local", replay_size=MAX_REPLAY_SIZE)  # 78 floats: within both bounds
    with pytest.raises(AgentError, match="obs 'position'"):
        AgentConfig.for_algo("ddqna", local_view=7)
