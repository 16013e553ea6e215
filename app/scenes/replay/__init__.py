"""The replay scene as a package: ``ReplayScene`` (widgets, playback, events), ``ReplayTests``
(the test episodes on a worker thread), ``ReplayPanel`` (the side panel) and ``REPLAY_KEYS``.
The names of the old ``app.scenes.replay`` module are importable from here, loaded on first use."""

from __future__ import annotations

from app.lazy import lazy_names

_WHERE = {
    "MAZE_BUTTON_EDITOR": "scene",
    "MAZE_BUTTON_OWN": "scene",
    "ReplayScene": "scene",
    "MAX_TEST_EPISODES": "testing",
    "PLAY_SPEEDS": "panel",
    "REPLAY_KEYS": "keys",
}
__all__ = sorted(_WHERE)

__getattr__ = lazy_names(__name__, _WHERE)
