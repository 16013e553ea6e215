"""The layers: infra (the floor) imports nothing of the program, sim never loads pygame or
torch, agents never loads pygame; the rooms of infra/, sim/ and agents/ import one way, without
circles; in app/, core/ and ui/ never import a scene or a
command, ui/ never imports core/, and app/ has no circles either.

Each check imports every module of the package (found with pkgutil, so it grows with the
package) in a fresh interpreter and reports what ended up in ``sys.modules``.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

PROBE = r"""
import importlib, json, pkgutil, sys, traceback
package = importlib.import_module(sys.argv[1])
names, failures = [package.__name__], {}
def failed(name):
    failures[name] = traceback.format_exc(limit=3)
for info in pkgutil.walk_packages(package.__path__, package.__name__ + ".", onerror=failed):
    try:
        importlib.import_module(info.name)
        names.append(info.name)
    except Exception:
        failed(info.name)
banned = sys.argv[2].split(",")
loaded = sorted(m for m in sys.modules if m.split(".")[0] in banned)
print(json.dumps({"modules": names, "failures": failures, "loaded": loaded}))
"""


def probe(package: str, banned: list[str]) -> dict:
    proc = subprocess.run(
        [sys.executable, "-c", PROBE, package, ",".join(banned)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout.strip().splitlines()[-1])


def test_the_floor_imports_nothing_of_the_program():
    """infra/ stands under every layer: its modules import only each other of the program (read
    from the source, function-level imports included; no interpreter needed)."""
    graph = import_graph(("infra", "sim", "agents", "app"))
    floor = {name for name in graph if name == "infra" or name.startswith("infra.")}
    assert {"infra.fileio", "infra.yamlsafe", "infra.names", "infra.confine", "infra.paths"} <= floor
    above = {name: sorted(graph[name] - floor) for name in sorted(floor) if graph[name] - floor}
    assert above == {}


def test_sim_loads_neither_pygame_nor_torch():
    result = probe("sim", ["pygame", "torch"])
    assert not result["failures"], result["failures"]
    assert {"sim.constants", "sim.maze", "sim.astar", "sim.env", "sim.generate"} <= set(result["modules"])
    assert result["loaded"] == [], f"sim must not import {result['loaded']}"


def test_agents_does_not_load_pygame():
    result = probe("agents", ["pygame"])
    assert not result["failures"], "every module under agents/ must import:\n" + "\n".join(
        result["failures"].values()
    )
    assert result["loaded"] == [], f"agents must not import {result['loaded']}"


# ---------------------------------------------------------------------------- rooms and circles

#: The rooms of sim/ and agents/, lowest first: a module may import its own room and the rooms
#: below it, never one above (a function-level import counts: it is a dependency all the same).
ROOMS = (
    ("infra",),
    ("sim",),
    ("agents.errors", "agents.threads", "agents.curves"),
    # the planners and SB3 baselines need nothing of the learner; the learner may take its
    # guided moves from a planner (``guidance_planner: replan``)
    ("agents.baselines",),
    ("agents.learning",),
    ("agents.runs", "agents.bench"),
    ("agents.study",),
)


def import_graph(packages: tuple[str, ...] = ("infra", "sim", "agents")) -> dict[str, set[str]]:
    """Every module of ``packages`` and the modules of them it imports, read from the source
    (``import x.y`` and ``from x import y`` at any depth, ``x.y`` counted when it is a module)."""
    import ast

    paths = {}
    for package in packages:
        for path in (ROOT / package).rglob("*.py"):
            parts = list(path.relative_to(ROOT).with_suffix("").parts)
            paths[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    graph = {}
    for name, path in paths.items():
        found = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                found.update(alias.name for alias in node.names)
            elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
                found.add(node.module)
                found.update(f"{node.module}.{alias.name}" for alias in node.names)
        # a package's __init__ is not an edge of its own modules (importing x.y runs x first)
        graph[name] = {m for m in found if m in paths and m != name and not name.startswith(m + ".")}
    return graph


def room_of(module: str) -> int:
    """The index in ROOMS of the room holding ``module``."""
    for level, room in enumerate(ROOMS):
        if any(module == prefix or module.startswith(prefix + ".") for prefix in room):
            return level
    raise AssertionError(f"{module} is in no room of ROOMS; add it where it belongs")


def import_circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan's algorithm)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    circles = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        for other in sorted(graph[node]):
            if other not in index:
                visit(other)
                low[node] = min(low[node], low[other])
            elif other in stack:
                low[node] = min(low[node], index[other])
        if low[node] == index[node]:
            component = []
            while True:
                other = stack.pop()
                component.append(other)
                if other == node:
                    break
            if len(component) > 1:
                circles.append(sorted(component))

    for node in sorted(graph):
        if node not in index:
            visit(node)
    return circles


def test_no_import_circles():
    assert import_circles(import_graph()) == []


def test_the_circle_finder_finds_a_circle():
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    assert import_circles(graph) == [["a", "b", "c"]]


def test_no_room_imports_a_room_above_it():
    upward = [
        f"{module} (room {room_of(module)}) imports {other} (room {room_of(other)})"
        for module, imports in sorted(import_graph().items())
        for other in sorted(imports)
        if room_of(other) > room_of(module)
    ]
    assert upward == []


def test_the_graph_sees_function_level_imports():
    graph = import_graph()
    assert "agents.baselines.sb3" in graph["agents.runs.folder"]  # imported inside a method
    assert room_of("agents.study.report.figures") == len(ROOMS) - 1


# ---------------------------------------------------------------------------- the app's rooms


def test_no_import_circles_in_app():
    assert import_circles(import_graph(("app",))) == []


def test_core_and_ui_import_no_scene_and_ui_no_core():
    """The frame (core/) and the screen pieces (ui/) know no scene and no command (the game opens
    scenes by name, ``app.core.stack.SCENES``); ui/ knows no game either (it is handed what it draws)."""
    graph = import_graph(("app",))
    lower = ("app.core", "app.ui")
    wrong = [
        f"{module} imports {other}"
        for module, imports in sorted(graph.items())
        for other in sorted(imports)
        if (module.startswith(lower) and other.startswith(("app.scenes", "app.commands")))
        or (module.startswith("app.ui") and other.startswith("app.core"))
    ]
    assert wrong == []
    assert "app.ui.theme" in graph["app.ui.text"] and "app.core.keys" in graph["app.core.events"]


def _heavy_modules_loaded_by(statement: str) -> str:
    """Which of torch, numpy, gymnasium and pygame a fresh interpreter has loaded after ``statement``."""
    code = (
        f"import sys; {statement}; "
        "print(sorted({m.split('.')[0] for m in sys.modules} & {'torch', 'numpy', 'gymnasium', 'pygame'}))"
    )
    proc = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    return proc.stdout.strip()


def test_building_the_parser_loads_neither_torch_nor_numpy_nor_pygame():
    """Every command adds its own arguments (``add_arguments``): importing them must stay cheap, so
    ``--help`` and a bad argument answer at once and ``--threads`` is set before torch loads."""
    assert _heavy_modules_loaded_by("import main; main.build_parser()") == "[]"


def test_agent_settings_load_without_numpy():
    """What lets the ``train`` parser read the settings' defaults: ``AgentConfig`` and the env's
    options are plain Python (numpy would start its thread pools before ``--threads`` applies)."""
    assert _heavy_modules_loaded_by("import agents.learning.config, sim.options") == "[]"
