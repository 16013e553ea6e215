"""Names from files made safe: as one path component, and for printing on a terminal.

A maze's ``name`` comes from a YAML file someone handed over. It names the default run
folder and appears in every summary line, so ``../../x`` must not leave ``saves/runs``,
``a/b`` must not make nested folders, and an escape sequence must not reach the terminal.
"""

from __future__ import annotations

import re

#: Characters kept in a folder name; everything else becomes ``_``.
_UNSAFE = re.compile(r"[^A-Za-z0-9._=+-]+")
MAX_COMPONENT = 80


def safe_component(name: str, fallback: str = "maze") -> str:
    """``name`` as one printable path component: letters, digits and ``._=+-`` only, no
    leading dot (never ``.`` or ``..``, never hidden), at most 80 characters; ``fallback``
    when nothing is left."""
    return _UNSAFE.sub("_", str(name)).strip("._")[:MAX_COMPONENT].strip("._") or fallback


def printable(text: str) -> str:
    """``text`` with every non-printable character (escape sequences, newlines, NUL) shown as
    a Python escape, so one name prints as one harmless line."""
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in str(text))
