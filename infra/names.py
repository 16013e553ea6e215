"""Names from files made safe: as one path component, and for printing on a terminal.

A maze's ``name`` comes from a YAML file someone handed over; so do a study's name and the
values of its parameter grid. Whatever becomes part of a file or folder name goes through
:func:`safe_component`, the one rule: ``../../x`` must not leave the folder it is written
in, ``a/b`` must not make nested folders, a NUL or a 5000-character name must not reach the
file system, and an escape sequence must not reach the terminal (:func:`printable`) nor a
figure (:func:`label`).
"""

from __future__ import annotations

import hashlib
import re

#: Characters kept in a file name; every run of others becomes one ``_``.
_UNSAFE = re.compile(r"[^A-Za-z0-9._=-]+")
#: The longest component :func:`safe_component` returns (file systems allow 255 bytes).
MAX_COMPONENT = 80
#: ``-`` and this many hex digits of the full name's SHA-256 end a shortened name.
_HASH_DIGITS = 8


def safe_component(name: str, fallback: str = "maze", limit: int = MAX_COMPONENT) -> str:
    """``name`` as one printable path component: letters, digits and ``._=-`` only, no
    leading dot (never ``.`` or ``..``, never hidden), at most ``limit`` characters;
    ``fallback`` when nothing is left.

    A name longer than ``limit`` keeps its start and ends with ``-`` and 8 hex digits of the
    whole name's hash, so two long names that share a start stay two files.
    """
    text = str(name)
    clean = _UNSAFE.sub("_", text).strip("._")
    if len(clean) > limit:
        digest = hashlib.sha256(text.encode("utf-8", "surrogatepass")).hexdigest()[:_HASH_DIGITS]
        clean = f"{clean[: limit - _HASH_DIGITS - 1].rstrip('._')}-{digest}"
    return clean or fallback


def printable(text: str) -> str:
    """``text`` with every non-printable character (escape sequences, newlines, NUL) shown as
    a Python escape, so one name prints as one harmless line."""
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in str(text))


#: The longest name :func:`label` shows; a figure's title or tick label stays readable.
MAX_LABEL = 48


def label(text: str, limit: int = MAX_LABEL) -> str:
    """``text`` for a figure's title, legend or tick: :func:`printable`, and at most ``limit``
    characters, a longer one cut and ended with ``…``.

    A 5000-character maze name made matplotlib warn that the layout could not be made and
    drew a figure wider than any screen; a NUL made it warn of a missing glyph, raw on the
    terminal."""
    shown = printable(text)
    return shown if len(shown) <= limit else shown[: limit - 1] + "…"
