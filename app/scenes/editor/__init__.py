"""The editor scene as a package: ``EditorModel`` (the maze being edited, no pygame),
``EditorScene`` (widgets and events) with its mixins (tools, actions, panel, files, the A*
search), and ``EDITOR_KEYS``, the one table of its keys. The names of the old
``app.scenes.editor`` module are importable from here; they load on first use, so importing
the model alone (``app.scenes.editor.model``) never imports pygame."""

from __future__ import annotations

import importlib

_WHERE = {
    "GENERATE_FIELDS": "actions",
    "EditorModel": "model",
    "bresenham": "model",
    "EDITOR_KEYS": "keys",
    "TOOLS": "keys",
    "TOOL_KEYS": "keys",
    "TOOL_LABELS": "keys",
    "MOTION_LABELS": "tools",
    "EditorScene": "scene",
    "SearchAnimation": "search",
    "is_shipped": "files",
    "shipped_dir": "files",
}
__all__ = sorted(_WHERE)


def __getattr__(name: str):
    """``from app.scenes.editor import EditorScene`` and the other names, loaded from their module."""
    if name not in _WHERE:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(f"{__name__}.{_WHERE[name]}"), name)
