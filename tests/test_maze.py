"""sim.maze: the Maze model, the YAML file format and every way a maze file can be wrong."""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sim.constants import MAX_MAZE_FILE_BYTES
from sim.generate import generate_maze
from sim.maze import DynamicObstacle, Maze, MazeError

ROOT = Path(__file__).resolve().parent.parent
PAPER = ROOT / "saves" / "mazes" / "paper"

GOOD = """\
format: ddqna-maze/1
name: small
seed: 7
grid:
  - "S..."
  - ".#.."
  - "...O"
  - "...G"
"""


def _grid(*rows: str, head: str = "format: ddqna-maze/1\nname: t\n", tail: str = "") -> str:
    """A maze document whose grid rows start on file line 4 (line 3 is ``grid:``)."""
    return head + "grid:\n" + "".join(f'  - "{row}"\n' for row in rows) + tail


def _big_file() -> bytes:
    text = GOOD + "# padding\n" * (MAX_MAZE_FILE_BYTES // 10 + 10)
    assert len(text) > MAX_MAZE_FILE_BYTES
    return text.encode()


#: Every invalid maze file the maze format refuses: name -> (file content, the
#: fragments its error message must contain besides the file name). Also used by test_cli_sim.
BAD_FILES: dict[str, tuple[bytes, tuple[str, ...]]] = {
    "two_starts": (_grid("S..S", "....", "...G").encode(), ("2 starts", "[0, 0]", "[0, 3]", "grid")),
    "no_goal": (_grid("S...", "....", "....").encode(), ("no goal", "G", "grid")),
    "two_goals": (_grid("S..G", "....", "...G").encode(), ("2 goals", "grid")),
    "no_start": (_grid("....", "....", "...G").encode(), ("no start", "grid")),
    # grid rows are on lines 4, 5, 6, 7: the ragged one is line 6
    "ragged_rows": (_grid("S...", "....", "...", "...G").encode(), ("line 6", "grid row 2", "3 cells", "4")),
    "ragged_first_row": (_grid("S..", "....", "...G").encode(), ("line 5", "grid row 1", "4 cells", "3")),
    "unknown_character": (_grid("S...", "..X.", "...G").encode(), ("line 5", "'X'", "column 2")),
    "unknown_key": (
        _grid("S...", "....", "...G", tail="colour: red\n").encode(),
        ("'colour'", "known keys"),
    ),
    "unknown_obstacle_key": (
        _grid("S...", "..O.", "...G", tail="dynamic_obstacles:\n  - cell: [1, 2]\n    speed: 3\n").encode(),
        ("dynamic_obstacles[0]", "'speed'"),
    ),
    "too_small": (_grid("SG", "..").encode(), ("2x2", "between 3 and 64")),
    "too_few_rows": (_grid("S..", "..G").encode(), ("2x3", "between 3 and 64")),
    "too_wide": (_grid("S" + "." * 64, "." * 65, "." * 64 + "G").encode(), ("3x65", "between 3 and 64")),
    "too_tall": (_grid("S..", *["..."] * 63, "..G").encode(), ("65x3", "between 3 and 64")),
    "goal_unreachable": (_grid("S...", "..##", "..#G").encode(), ("cannot be reached", "[2, 3]", "[0, 0]")),
    "goal_behind_corner": (_grid("S.#.", "..#.", ".#..", "#..G").encode(), ("cannot be reached",)),
    "obstacle_on_wall": (
        _grid(
            "S...", ".#O.", "...G", tail="dynamic_obstacles:\n  - cell: [1, 1]\n    motion: static\n"
        ).encode(),
        ("dynamic_obstacles[0].cell", "[1, 1]", "wall"),
    ),
    "obstacle_without_O": (
        _grid("S...", "....", "...G", tail="dynamic_obstacles:\n  - cell: [1, 1]\n").encode(),
        ("dynamic_obstacles[0].cell", "no O"),
    ),
    "obstacle_outside": (
        _grid("S...", "..O.", "...G", tail="dynamic_obstacles:\n  - cell: [9, 1]\n").encode(),
        ("dynamic_obstacles[0].cell", "outside"),
    ),
    "obstacle_described_twice": (
        _grid(
            "S...", "..O.", "...G", tail="dynamic_obstacles:\n  - cell: [1, 2]\n  - cell: [1, 2]\n"
        ).encode(),
        ("dynamic_obstacles[1].cell", "dynamic_obstacles[0]"),
    ),
    "unknown_motion": (
        _grid(
            "S...", "..O.", "...G", tail="dynamic_obstacles:\n  - cell: [1, 2]\n    motion: teleport\n"
        ).encode(),
        ("dynamic_obstacles[0].motion", "'teleport'", "random_walk"),
    ),
    "patrol_without_waypoints": (
        _grid(
            "S...", "..O.", "...G", tail="dynamic_obstacles:\n  - cell: [1, 2]\n    motion: patrol\n"
        ).encode(),
        ("dynamic_obstacles[0].waypoints", "patrol"),
    ),
    "waypoint_on_wall": (
        _grid(
            "S...",
            "#.O.",
            "...G",
            tail="dynamic_obstacles:\n  - cell: [1, 2]\n    motion: patrol\n    waypoints: [[1, 0]]\n",
        ).encode(),
        ("dynamic_obstacles[0]: waypoint 0", "[1, 0]", "wall"),
    ),
    "waypoint_unreachable": (  # (3, 4) is a free pocket cut off by walls
        _grid(
            "S....",
            ".O...",
            "..G##",
            "...#.",
            tail="dynamic_obstacles:\n  - cell: [1, 1]\n    motion: patrol\n    waypoints: [[3, 4]]\n",
        ).encode(),
        ("dynamic_obstacles[0].waypoints", "waypoints cannot be reached"),
    ),
    "yaml_syntax_error": (
        _grid("S...", "....", "...G").replace('  - "...."', ' - "...."').encode(),
        ("line 5", "not valid YAML"),
    ),
    "yaml_unclosed_bracket": (
        b'format: ddqna-maze/1\nname: t\ngrid: ["S...", "....",\n',
        ("line 4", "not valid YAML"),
    ),
    "yaml_control_character": (
        b"format: ddqna-maze/1\nname: a\x07b\ngrid: []\n",
        ("line 2", "not valid YAML", "0x0007"),
    ),
    "duplicate_key": (
        _grid("S...", "....", "...G").replace("name: t\n", "name: t\nname: u\n").encode(),
        ("line 3", "'name'", "twice"),
    ),
    "empty_file": (b"", ("empty",)),
    "blank_file": (b"  \n\n\t\n", ("empty",)),
    "comments_only": (b"# nothing here\n", ("empty",)),
    "top_level_list": (b"- a\n- b\n", ("mapping",)),
    "missing_format": (
        _grid("S...", "....", "...G", head="name: t\n").encode(),
        ("'format'", "ddqna-maze/1"),
    ),
    "wrong_format": (
        _grid("S...", "....", "...G", head="format: ddqna-maze/9\n").encode(),
        ("'format'", "ddqna-maze/9"),
    ),
    "missing_grid": (b"format: ddqna-maze/1\nname: t\n", ("'grid'", "missing")),
    "grid_row_not_text": (
        b"format: ddqna-maze/1\ngrid:\n  - S...\n  - 1234\n  - ...G\n",
        ("line 4", "grid row 1"),
    ),
    "bad_seed": (
        _grid("S...", "....", "...G", head="format: ddqna-maze/1\nseed: lots\n").encode(),
        ("'seed'", "integer"),
    ),
    "binary_garbage": (bytes(np.random.default_rng(0).integers(0, 256, 4096, dtype=np.uint8)), ("binary",)),
    "not_utf8": (b"format: ddqna-maze/1\nname: caf\xe9\n", ("line 2", "byte 30", "UTF-8")),
    "over_1_mib": (_big_file(), ("1 MiB", "bytes")),
}


@pytest.fixture
def write(tmp_path):
    """``write(name, content)`` -> path of a file holding ``content`` (bytes or text)."""

    def _write(name: str, content: bytes | str) -> Path:
        path = tmp_path / name
        path.write_bytes(content if isinstance(content, bytes) else content.encode())
        return path

    return _write


# ---------------------------------------------------------------------------- invalid files
@pytest.mark.parametrize("case", sorted(BAD_FILES))
def test_invalid_file_raises_maze_error_naming_file_and_place(case, write):
    content, fragments = BAD_FILES[case]
    path = write(f"{case}.yaml", content)
    with pytest.raises(MazeError) as caught:
        Maze.load(path)
    message = str(caught.value)
    assert message.startswith(f"{path}: "), message
    for fragment in fragments:
        assert fragment in message, f"{fragment!r} not in {message!r}"
    assert "\n" not in message, "the CLI prints the message as one line"


def test_missing_file_and_folder(tmp_path):
    with pytest.raises(MazeError, match="no such file"):
        Maze.load(tmp_path / "nope.yaml")
    with pytest.raises(MazeError, match="folder"):
        Maze.load(tmp_path)


@pytest.mark.skipif(not Path("/dev/zero").exists(), reason="needs /dev/zero")
def test_endless_device_is_refused_without_reading_it_all():
    with pytest.raises(MazeError, match="is a device, not a maze file"):
        Maze.load("/dev/zero")


def test_maze_error_is_one_type_and_a_value_error():
    assert issubclass(MazeError, ValueError)


def test_from_text_names_its_source():
    with pytest.raises(MazeError, match=r"^mine\.yaml: .*2 starts"):
        Maze.from_text(_grid("S..S", "....", "...G"), source="mine.yaml")
    with pytest.raises(MazeError, match=r"^<text>: "):
        Maze.from_text("")


@pytest.mark.parametrize(
    "obstacles, fragment",
    [
        ([DynamicObstacle((0, 0))], "start or the goal"),
        ([DynamicObstacle((1, 1))], "on a wall"),
        ([DynamicObstacle((2, 2)), DynamicObstacle((2, 2), "static")], "share"),
        ([DynamicObstacle((2, 2), "fly")], "unknown motion"),
        ([DynamicObstacle((2, 2), "patrol")], "at least one waypoint"),
        ([DynamicObstacle((2, 2), "patrol", ((9, 9),))], "outside the grid"),
    ],
)
def test_validate_catches_mazes_built_in_code(obstacles, fragment):
    walls = np.zeros((4, 4), dtype=bool)
    walls[1, 1] = True
    maze = Maze(walls, (0, 0), (3, 3), obstacles)
    with pytest.raises(MazeError, match=fragment):
        maze.validate("code")


def test_validate_start_goal_problems():
    walls = np.zeros((4, 4), dtype=bool)
    with pytest.raises(MazeError, match="same cell"):
        Maze(walls, (0, 0), (0, 0)).validate()
    walls[3, 3] = True
    with pytest.raises(MazeError, match="goal .* on a wall"):
        Maze(walls, (0, 0), (3, 3)).validate()
    with pytest.raises(MazeError, match="outside"):
        Maze(walls, (0, 0), (4, 0)).validate()


# ---------------------------------------------------------------------------- valid files
def test_good_file_loads(write):
    maze = Maze.load(write("small.yaml", GOOD))
    assert maze.shape == (4, 4) and maze.rows == 4 and maze.cols == 4
    assert maze.start == (0, 0) and maze.goal == (3, 3)
    assert maze.walls.dtype == bool and maze.walls.tolist()[1] == [False, True, False, False]
    assert int(maze.walls.sum()) == 1
    assert maze.obstacles == [DynamicObstacle((2, 3), "random_walk")]
    assert maze.name == "small" and maze.seed == 7
    assert maze.grid_rows() == ["S...", ".#..", "...O", "...G"]


def test_name_defaults_to_file_stem(write):
    maze = Maze.load(write("my-maze.yaml", _grid("S...", "....", "...G", head="format: ddqna-maze/1\n")))
    assert maze.name == "my-maze" and maze.seed is None


def test_windows_line_endings_and_bom_load_fine(write):
    plain = Maze.load(write("plain.yaml", GOOD))
    crlf = Maze.load(write("crlf.yaml", GOOD.replace("\n", "\r\n").encode()))
    bom = Maze.load(write("bom.yaml", b"\xef\xbb\xbf" + GOOD.encode()))
    both = Maze.load(write("both.yaml", b"\xef\xbb\xbf" + GOOD.replace("\n", "\r\n").encode()))
    assert plain == crlf == bom == both


def test_error_line_numbers_survive_crlf_and_bom(write):
    content = _grid("S...", "....", "...", "...G").replace("\n", "\r\n").encode()
    with pytest.raises(MazeError, match="line 6"):
        Maze.load(write("crlf.yaml", b"\xef\xbb\xbf" + content))


def test_grid_as_block_string(write):
    text = "format: ddqna-maze/1\ngrid: |\n  S...\n  .#..\n  ...G\n"
    maze = Maze.load(write("block.yaml", text))
    assert maze.grid_rows() == ["S...", ".#..", "...G"]
    with pytest.raises(MazeError, match="line 5"):
        Maze.from_text(text.replace("...G", "..G"))


def test_largest_and_smallest_sizes_load():
    small = Maze.from_text(_grid("S..", "...", "..G"))
    assert (small.rows, small.cols, small.start, small.goal) == (3, 3, (0, 0), (2, 2))
    large = Maze.from_text(_grid("S" + "." * 63, *["." * 64] * 62, "." * 63 + "G"))
    assert (large.rows, large.cols, large.start, large.goal) == (64, 64, (0, 0), (63, 63))
    assert large.grid_rows()[0] == "S" + "." * 63 and large.grid_rows()[-1] == "." * 63 + "G"


def test_patrol_waypoints_load(write):
    text = _grid(
        "S.....",
        ".O....",
        "....#.",
        ".....G",
        tail="dynamic_obstacles:\n  - cell: [1, 1]\n    motion: patrol\n    waypoints: [[1, 5], [3, 1]]\n",
    )
    maze = Maze.load(write("patrol.yaml", text))
    assert maze.obstacles == [DynamicObstacle((1, 1), "patrol", ((1, 5), (3, 1)))]
    again = Maze.from_text(maze.to_text())
    assert again == maze and again.obstacles[0].waypoints == ((1, 5), (3, 1))


def test_per_obstacle_motion_overrides(make_maze):
    maze = make_maze(
        ["S....", ".O...", "...O.", "O...G"],
        obstacles=[
            {"cell": [2, 3], "motion": "static"},
            {"cell": [3, 0], "motion": "patrol", "waypoints": [[3, 2]]},
        ],
    )
    motions = {o.cell: o.motion for o in maze.obstacles}
    assert motions == {(1, 1): "random_walk", (2, 3): "static", (3, 0): "patrol"}
    assert [o.cell for o in maze.obstacles] == sorted(motions)


def test_dynamic_obstacle_normalises_cells():
    a = DynamicObstacle([np.int64(1), 2], "patrol", [[3, np.int32(4)]])
    assert a == DynamicObstacle((1, 2), "patrol", ((3, 4),))
    assert type(a.cell[0]) is int and hash(a) == hash(DynamicObstacle((1, 2), "patrol", ((3, 4),)))


# ---------------------------------------------------------------------------- round trips
def _round_trip_file(maze: Maze, folder: Path) -> Maze:
    path = folder / "maze.yaml"
    maze.save(path)
    assert not [p for p in folder.iterdir() if p.name != "maze.yaml"], "no temporary file left behind"
    return Maze.load(path)


def test_save_load_equal(tmp_path, make_maze):
    maze = make_maze(
        ["S..#..", ".O....", "..##..", "....OG"],
        obstacles=[{"cell": [3, 4], "motion": "patrol", "waypoints": [[0, 5], [3, 3]]}],
        name="hand made",
        seed=99,
    )
    loaded = _round_trip_file(maze, tmp_path)
    assert loaded == maze
    assert loaded.to_text() == maze.to_text()
    assert Maze.from_text(maze.to_text()) == maze
    assert Maze.from_dict(maze.to_dict()) == maze


def test_maze_equality_sees_every_field(make_maze):
    base = make_maze(["S...", "..O.", "...G"])
    assert base == make_maze(["S...", "..O.", "...G"])
    assert base != make_maze(["S...", "..O.", "...G"], name="other")
    assert base != make_maze(["S...", "..O.", "...G"], seed=1)
    assert base != make_maze(["S...", "..O.", "...G"], motion="static")
    assert base != make_maze(["S...", "#.O.", "...G"])
    assert base != make_maze(["S...", "....", "...G"])


def test_saved_file_reads_like_the_maze(tmp_path, make_maze):
    maze = make_maze(["S..#", ".O..", "...G"], motion="static")
    maze.save(tmp_path / "m.yaml")
    text = (tmp_path / "m.yaml").read_text()
    assert text.startswith("format: ddqna-maze/1\n")
    assert '  - "S..#"\n  - ".O.."\n  - "...G"\n' in text
    assert "motion: static" in text


@pytest.mark.parametrize("path", sorted(PAPER.glob("*.yaml")), ids=lambda p: p.stem)
def test_shipped_files_round_trip(path):
    maze = Maze.load(path)
    assert maze.name == path.stem
    assert Maze.from_text(maze.to_text()) == maze
    assert maze.to_text() == path.read_text(), "shipped files are exactly what save() writes"


@settings(deadline=None, derandomize=True)
@given(
    rows=st.integers(3, 20),
    cols=st.integers(3, 20),
    density=st.sampled_from([0.0, 0.1, 0.25]),
    n_dynamic=st.integers(0, 3),
    seed=st.integers(0, 2**32 - 1),
    placement=st.sampled_from(["random", "on_path"]),
    motion=st.sampled_from(["random_walk", "static"]),
    name=st.one_of(st.none(), st.text(min_size=1, max_size=20)),
)
def test_generated_mazes_round_trip(rows, cols, density, n_dynamic, seed, placement, motion, name):
    try:
        maze = generate_maze(
            rows,
            cols,
            density=density,
            n_dynamic=n_dynamic,
            seed=seed,
            placement=placement,
            motion=motion,
            name=name,
        )
    except ValueError:
        return  # e.g. no room on a tiny grid's path for the obstacles: covered in test_generate
    maze.validate()
    assert Maze.from_text(maze.to_text()) == maze
    with tempfile.TemporaryDirectory() as folder:
        assert _round_trip_file(maze, Path(folder)) == maze


# ---------------------------------------------------------------------------- the schema's words
HEAD = 'format: ddqna-maze/1\ngrid: ["S..", ".O.", "..G"]\n'


@pytest.mark.parametrize(
    "tail, message",
    [
        ("0: 1\n", "unknown key 0; known keys are format, name, seed, grid, dynamic_obstacles"),
        ("name: null\n", "field 'name' must be text, got None"),
        ("seed: 1.5\n", "field 'seed' must be an integer, got 1.5"),
        (
            "dynamic_obstacles: {cell: [1, 1]}\n",
            "field 'dynamic_obstacles' must be a list of {cell, motion, waypoints}, got {'cell': [1, 1]}",
        ),
        (
            "dynamic_obstacles: [[1, 1]]\n",
            "dynamic_obstacles[0]: must be a mapping with cell, motion and optional waypoints",
        ),
        (
            "dynamic_obstacles: [{cell: [1, true]}]\n",
            "dynamic_obstacles[0].cell: must be a cell [row, col] of two integers, got [1, True]",
        ),
        (
            "dynamic_obstacles: [{cell: [1, 1], motion: [patrol]}]\n",
            "dynamic_obstacles[0].motion: unknown motion ['patrol']; use one of random_walk, patrol, static, bounce",
        ),
        (
            "dynamic_obstacles: [{cell: [1, 1], waypoints: [[0, 1], [2]]}]\n",
            "dynamic_obstacles[0].waypoints[1]: must be a cell [row, col] of two integers, got [2]",
        ),
        (
            "dynamic_obstacles: [{cell: [1, 1], waypoints: [[0, 5]]}]\n",
            "dynamic_obstacles[0]: waypoint 0 [0, 5] is outside the grid",
        ),
    ],
)
def test_the_schemas_refusals_are_the_files_one_line(tail, message):
    """pydantic finds these; the message is the maze file's own line, never a ValidationError."""
    with pytest.raises(MazeError) as caught:
        Maze.from_text(HEAD + tail, source="m.yaml")
    assert str(caught.value) == f"m.yaml: {message}"


def test_a_number_is_a_name_and_null_lists_are_none():
    maze = Maze.from_text(HEAD + "name: 7\nseed: null\ndynamic_obstacles: null\n")
    assert (maze.name, maze.seed, maze.obstacles) == ("7", None, [DynamicObstacle((1, 1))])
    again = Maze.from_text(HEAD + "dynamic_obstacles: [{cell: [1, 1], motion: static, waypoints: null}]\n")
    assert again.obstacles == [DynamicObstacle((1, 1), "static")]


def test_a_blank_file_and_one_of_comments_are_empty_in_the_same_words():
    messages = set()
    for text in ("", "  \n\t\n", "# nothing here\n", "~\n"):  # a tab alone is no YAML, but blank
        with pytest.raises(MazeError) as info:
            Maze.from_text(text, source="m.yaml")
        messages.add(str(info.value))
    assert messages == {
        "m.yaml: the file is empty; a maze file needs at least `format: ddqna-maze/1` and a `grid:`"
    }
