"""The replay scene as a package: ``ReplayScene`` (widgets, playback, events), ``ReplayTests``
(the test episodes on a worker thread), ``ReplayPanel`` (the side panel) and ``REPLAY_KEYS``.
The names of the old ``app.scenes.replay`` module are importable from here, loaded on first use."""

from __future__ import annotations

import importlib

_WHERE = {
    "MAZE_BUTTON_EDITOR": "scene",
    "MAZE_BUTTON_OWN": "scene",
    "ReplayScene": "scene",
    "MAX_TEST_EPISODES": "testing",
    "PLAY_SPEEDS": "panel",
    "REPLAY_KEYS": "keys",
}
__all__ = sorted(_WHERE)


def __getattr__(name: str):
    """``from app.scenes.replay import ReplayScene`` and the other names, loaded from their module."""
    if name not in _WHERE:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(f"{__name__}.{_WHERE[name]}"), name)
