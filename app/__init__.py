"""Application layer: the pygame-ce + pygame-gui program and the command-line glue.

The only layer that imports pygame; it never does so at import time of this package. Its rooms:
``core`` (the loop, scenes stack, events, window, modals, keys, overlays), ``ui`` (screen pieces
that know no scene), ``scenes``, ``commands``; ``autosave`` and ``bench_gui`` serve the whole app.
"""

from pathlib import Path

from infra import paths


def project_root() -> Path:
    """Where the app writes runs, autosaves and screenshots: the checkout holding main.py, or the
    current folder when the program is installed (``infra.paths.work_root``)."""
    return paths.work_root()


def data_root() -> Path:
    """Where the shipped mazes and agents are read from: the checkout, or the installed copy's
    data folder (``infra.paths.data_root``)."""
    return paths.data_root()
