"""The app's mixins and what they need of their hosts: each mixin's ``Protocol`` names exactly
what its methods use of ``self`` beyond the mixin's own members, and the class it is mixed into
(the game, the editor, the train view, the replay view, built under SDL's dummy driver) has
every member of it. So a renamed attribute or method fails here, not in front of a class.
"""

from __future__ import annotations

import ast
import importlib
import inspect
import textwrap
import types

import pytest
from test_app_scenes import PAPER, game, open_scene  # noqa: F401  (the game fixture)

from sim.maze import Maze

#: (module, mixin, its Protocol, the host it is mixed into)
MIXINS = (
    ("app.core.window", "WindowHost", "WindowHostNeeds", "game"),
    ("app.core.modals", "ModalHost", "ModalHostNeeds", "game"),
    ("app.core.stack", "SceneStack", "SceneStackNeeds", "game"),
    ("app.core.events", "EventRouter", "EventRouterNeeds", "game"),
    ("app.scenes.editor.actions", "EditorActions", "EditorActionsHost", "editor"),
    ("app.scenes.editor.files", "EditorFiles", "EditorFilesHost", "editor"),
    ("app.scenes.editor.panel", "EditorPanel", "EditorPanelHost", "editor"),
    ("app.scenes.editor.tools", "EditorTools", "EditorToolsHost", "editor"),
    ("app.scenes.editor.search", "EditorSearch", "EditorSearchHost", "editor"),
    ("app.scenes.train.family", "TrainFamily", "TrainFamilyHost", "train"),
    ("app.scenes.train.settings", "TrainSettings", "TrainSettingsHost", "train"),
    ("app.scenes.replay.panel", "ReplayPanel", "ReplayPanelHost", "replay"),
    ("app.scenes.replay.testing", "ReplayTests", "ReplayTestsHost", "replay"),
)
IDS = [m[1] for m in MIXINS]


def classes(module_name: str, mixin: str, protocol: str):
    module = importlib.import_module(module_name)
    return getattr(module, mixin), getattr(module, protocol)


def protocol_members(protocol: type) -> set[str]:
    """The attributes (annotations) and methods and properties a Protocol declares."""
    names = set(protocol.__dict__.get("__annotations__", {}))
    names.update(
        name
        for name, value in vars(protocol).items()
        if isinstance(value, (types.FunctionType, property)) and not name.startswith("__")
    )
    return names


def self_uses(mixin: type) -> tuple[set[str], set[str], set[str]]:
    """What the mixin's source does with ``self``: (read, only assigned, looked up with a default)."""
    tree = ast.parse(textwrap.dedent(inspect.getsource(mixin)))
    read, stored, optional = set(), set(), set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and node.value.id == "self":
            (stored if isinstance(node.ctx, ast.Store) else read).add(node.attr)
        elif (  # getattr(self, "name", default): the mixin copes without it
            isinstance(node, ast.Call)
            and isinstance(node.func, ast.Name)
            and node.func.id == "getattr"
            and len(node.args) == 3
            and isinstance(node.args[0], ast.Name)
            and node.args[0].id == "self"
            and isinstance(node.args[1], ast.Constant)
        ):
            optional.add(node.args[1].value)
    return read, stored - read, optional


def own_members(mixin: type) -> set[str]:
    return {name for name in vars(mixin) if not name.startswith("__")} | set(
        vars(mixin).get("__annotations__", {})
    )


def missing_members(host: object, protocol: type) -> list[str]:
    """The Protocol's members ``host`` lacks, looked up without running a property."""
    return sorted(
        name
        for name in protocol_members(protocol)
        if name not in vars(host) and not any(name in vars(k) for k in type(host).__mro__)
    )


@pytest.mark.parametrize("module_name, mixin, protocol, _host", MIXINS, ids=IDS)
def test_each_protocol_names_exactly_what_its_mixin_uses_of_self(module_name, mixin, protocol, _host):
    mixin, protocol = classes(module_name, mixin, protocol)
    read, stored, optional = self_uses(mixin)
    own, declared = own_members(mixin), protocol_members(protocol)
    assert sorted(read - own - optional - declared) == [], f"{mixin.__name__} uses these, undeclared"
    assert sorted(declared - read - stored) == [], f"{protocol.__name__} declares these, never used"
    assert sorted(declared & own) == [], f"{protocol.__name__} declares what {mixin.__name__} defines"


@pytest.mark.parametrize("module_name, mixin, protocol, _host", MIXINS, ids=IDS)
def test_every_method_of_a_mixin_takes_its_protocol_as_self(module_name, mixin, protocol, _host):
    tree = ast.parse(textwrap.dedent(inspect.getsource(classes(module_name, mixin, protocol)[0])))
    methods = [n for n in tree.body[0].body if isinstance(n, ast.FunctionDef)]
    assert methods
    unannotated = [
        m.name for m in methods if ast.unparse(m.args.args[0].annotation or ast.Constant(None)) != protocol
    ]
    assert unannotated == []


@pytest.fixture
def hosts(game):  # noqa: F811
    """The game and one scene of each kind built from mixins, opened (built) under the dummy driver."""
    from agents.runs.shipped import SEEING_AGENT
    from app.scenes.editor import EditorScene
    from app.scenes.replay import ReplayScene
    from app.scenes.train import TrainScene

    maze = Maze.load(PAPER / "env-01.yaml")
    return {
        "game": game,
        "editor": open_scene(game, EditorScene(game, maze)),
        "train": open_scene(game, TrainScene(game, maze, episodes=3)),
        "replay": open_scene(game, ReplayScene(game, SEEING_AGENT)),
    }


@pytest.mark.slow  # the train view builds its network: about 3 s
def test_every_host_has_what_its_mixins_need(hosts):
    missing = {}
    for module_name, mixin, protocol, host in MIXINS:
        mixin, protocol = classes(module_name, mixin, protocol)
        assert isinstance(hosts[host], mixin)
        if gaps := missing_members(hosts[host], protocol):
            missing[f"{type(hosts[host]).__name__} for {mixin.__name__}"] = gaps
    assert missing == {}
    # the check sees a renamed attribute: the editor without its generate form's values
    editor = hosts["editor"]
    del editor.form_values
    _, protocol = classes("app.scenes.editor.actions", "EditorActions", "EditorActionsHost")
    assert missing_members(editor, protocol) == ["form_values"]
