"""DESIGN section 1: sim never loads pygame or torch; agents never loads pygame.

Each check imports every module of the package (found with pkgutil, so it grows with the
package) in a fresh interpreter and reports what ended up in ``sys.modules``.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

PROBE = r"""
import importlib, json, pkgutil, sys, traceback
package = importlib.import_module(sys.argv[1])
names, failures = [package.__name__], {}
def failed(name):
    failures[name] = traceback.format_exc(limit=3)
for info in pkgutil.walk_packages(package.__path__, package.__name__ + ".", onerror=failed):
    try:
        importlib.import_module(info.name)
        names.append(info.name)
    except Exception:
        failed(info.name)
banned = sys.argv[2].split(",")
loaded = sorted(m for m in sys.modules if m.split(".")[0] in banned)
print(json.dumps({"modules": names, "failures": failures, "loaded": loaded}))
"""


def probe(package: str, banned: list[str]) -> dict:
    proc = subprocess.run(
        [sys.executable, "-c", PROBE, package, ",".join(banned)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout.strip().splitlines()[-1])


def test_sim_loads_neither_pygame_nor_torch():
    result = probe("sim", ["pygame", "torch"])
    assert not result["failures"], result["failures"]
    assert {"sim.constants", "sim.maze", "sim.astar", "sim.env", "sim.generate", "sim.fileio"} <= set(
        result["modules"]
    )
    assert result["loaded"] == [], f"sim must not import {result['loaded']}"


def test_agents_does_not_load_pygame():
    if not (ROOT / "agents" / "__init__.py").exists():
        pytest.skip("no agents package yet")
    result = probe("agents", ["pygame"])
    assert not result["failures"], "every module under agents/ must import:\n" + "\n".join(
        result["failures"].values()
    )
    assert result["loaded"] == [], f"agents must not import {result['loaded']}"
