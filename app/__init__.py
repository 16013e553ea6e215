"""Application layer: the pygame-ce + pygame-gui program and the command-line glue.

The only layer that imports pygame; it never does so at import time of this package.
"""

from pathlib import Path


def project_root() -> Path:
    """The repository root (the folder holding main.py)."""
    return Path(__file__).resolve().parent.parent
