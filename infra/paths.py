"""Where the program finds the files it ships, and where it writes its own.

Run from a checkout (``python main.py``, ``make run``) both are the checkout, as always. Installed
(``pip install .``), the packages sit in site-packages, which is no place to write in: the shipped
data (``assets/``, ``saves/mazes/``, ``saves/agents/``) is installed as data files under
``share/ddqna-maze-lab/`` of the environment, and runs, autosaves and screenshots go under the
current folder (``saves/runs/`` there), as the command line's relative ``saves/runs`` always did.
"""

from __future__ import annotations

import site
import sys
import sysconfig
from pathlib import Path

#: The folder above ``sim/``: the checkout when run from one, site-packages once installed.
CODE_ROOT = Path(__file__).resolve().parent.parent
#: The folder under an environment's data prefix that ``pyproject.toml`` installs the data into.
DATA_DIR_NAME = "ddqna-maze-lab"


def is_checkout(root: Path | None = None) -> bool:
    """True when ``root`` (default: the folder above ``sim/``) is a source tree of the project
    (``main.py`` beside the packages and the shipped mazes)."""
    root = CODE_ROOT if root is None else root
    return (root / "main.py").is_file() and (root / "saves" / "mazes").is_dir()


def installed_data_root() -> Path | None:
    """``share/ddqna-maze-lab`` of the environment (or the user's scheme) this copy was installed
    in, or None when there is none."""
    prefixes = [sysconfig.get_path("data"), sys.prefix, getattr(site, "USER_BASE", None)]
    for prefix in prefixes:
        if prefix:
            candidate = Path(prefix) / "share" / DATA_DIR_NAME
            if (candidate / "saves" / "mazes").is_dir():
                return candidate
    return None


def data_root() -> Path:
    """The folder holding the shipped ``assets/`` and ``saves/mazes``, ``saves/agents``: the
    checkout, else the installed copy's data folder (the checkout's place when neither is found,
    so a message names the path that was looked for)."""
    if is_checkout():
        return CODE_ROOT
    return installed_data_root() or CODE_ROOT


def work_root() -> Path:
    """The folder runs, autosaves and screenshots are written under: the checkout when run from
    one, else the current folder."""
    return CODE_ROOT if is_checkout() else Path.cwd()
