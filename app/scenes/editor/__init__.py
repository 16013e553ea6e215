"""The editor scene as a package: ``EditorModel`` (the maze being edited, no pygame),
``EditorScene`` (widgets and events) with its mixins (tools, actions, panel, files, the A*
search), and ``EDITOR_KEYS``, the one table of its keys. The names of the old
``app.scenes.editor`` module are importable from here; they load on first use, so importing
the model alone (``app.scenes.editor.model``) never imports pygame."""

from __future__ import annotations

from app.lazy import lazy_names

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

__getattr__ = lazy_names(__name__, _WHERE)
