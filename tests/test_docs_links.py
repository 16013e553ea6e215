"""The README's links into the repository point at files that exist (a report moved to
``docs/results/collide/`` left two dangling links once)."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def test_every_repository_path_the_readme_links_exists():
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    targets = set(re.findall(r"\]\(((?:docs|saves|assets|agents|app|sim|tests)/[^)#\s]+)\)", text))
    assert len(targets) > 10  # the pattern still finds the README's links
    missing = sorted(t for t in targets if not (ROOT / t).exists())
    assert not missing, missing
