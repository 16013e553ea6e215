"""Application layer: the pygame-ce + pygame-gui program and the command-line glue.

The only layer that imports pygame; it never does so at import time of this package. Its rooms:
``core`` (the loop, scenes stack, events, window, modals, keys, overlays), ``ui`` (screen pieces
that know no scene), ``scenes``, ``commands``; ``autosave`` and ``bench_gui`` serve the whole app.
"""

from pathlib import Path


def project_root() -> Path:
    """The repository root (the folder holding main.py)."""
    return Path(__file__).resolve().parent.parent
