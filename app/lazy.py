"""Names a package re-exports from its modules, each loaded on first use.

A scene package (``app.scenes.train``, ``editor``, ``replay``) offers its modules' names at the
package level without importing those modules, so importing one part (the pygame-free train
controller) never loads the rest.
"""

from __future__ import annotations

import importlib
from typing import Any, Callable


def lazy_names(package: str, where: dict[str, str]) -> Callable[[str], Any]:
    """A module ``__getattr__`` for ``package``: ``name`` comes from ``package.<where[name]>``."""

    def __getattr__(name: str) -> Any:
        if name not in where:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        return getattr(importlib.import_module(f"{package}.{where[name]}"), name)

    return __getattr__
