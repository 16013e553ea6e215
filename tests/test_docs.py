"""The documentation stays inside the repository and points at things that exist.

Every Markdown file a reader opens (README.md, CONTRIBUTING.md, everything under docs/) is read
for links (``[text](target)``, images too) and for repository paths written in the text
(``agents/learning/presets.py``, ``docs/results/paper/report.md``). A link that leaves the
repository (a web address, an absolute path, ``../`` past the root) or a path that names no
file fails, and so does a reference to a design document or paper kept outside it.
"""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

#: The folders and files a path in the text may start with (the repository's top level).
TOP = ("docs", "saves", "assets", "agents", "app", "sim", "tests")
#: Folders the program writes at run time: a path under them names what a run makes, not a file here.
RUNTIME = ("saves/runs", "saves/autosave", "saves/screenshots")
#: A path with one of these in it is a pattern or a placeholder (``saves/runs/<maze>__…``, ``job-N``).
PLACEHOLDER = re.compile(r"[<>…*{}$]|\bDIR\b|\bRUN\b|-N\b|\bNAME\b|\bFILE\b|XXXX")
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")
PATH = re.compile(r"(?<![\w./-])((?:\.\./)*(?:%s)/[\w./=*<>…{}-]*[\w/*>}])" % "|".join(TOP))
#: What once pointed outside: the design contract and the paper kept beside the repository, and
#: the development machine's own folders (``/work/...``), which a clone does not have.
OUTSIDE = re.compile(r"DESIGN\.md|DESIGN section|DESIGN §|\.\./shared|/work/|shared/paper")


def doc_files() -> list[Path]:
    """README.md, CONTRIBUTING.md and every tracked or new Markdown file under docs/."""
    listed = subprocess.run(
        ["git", "ls-files", "--cached", "--others", "--exclude-standard", "docs"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
    ).stdout.split()
    files = [ROOT / "README.md", ROOT / "CONTRIBUTING.md"]
    files += sorted(ROOT / name for name in listed if name.endswith(".md") and (ROOT / name).is_file())
    return files


def inside(path: Path) -> bool:
    """True when ``path`` (resolved) lies in the repository."""
    try:
        path.resolve().relative_to(ROOT)
    except ValueError:
        return False
    return True


def problems(doc: Path) -> list[str]:
    """What is wrong with the links and paths of one Markdown file, one line each."""
    text = doc.read_text(encoding="utf-8")
    text = re.sub(r"<!--.*?-->", "", text, flags=re.S)
    found = []
    for target in LINK.findall(text):
        target = target.split("#", 1)[0]
        if not target:  # a link to a heading of the same page
            continue
        if re.match(r"^[a-z][a-z0-9+.-]*:", target) or target.startswith("/"):
            found.append(f"link leaves the repository: {target}")
        elif not inside(doc.parent / target):
            found.append(f"link leaves the repository: {target}")
        elif not (doc.parent / target).exists():
            found.append(f"link to nothing: {target}")
    for path in PATH.findall(text):
        if path.startswith("../"):
            candidate = doc.parent / path
            if not inside(candidate):
                found.append(f"path leaves the repository: {path}")
            elif not candidate.exists():
                found.append(f"path to nothing: {path}")
            continue
        if PLACEHOLDER.search(path) or path.startswith(RUNTIME) or path.rstrip("/") in RUNTIME:
            continue
        if not ((ROOT / path).exists() or (doc.parent / path).exists()):
            found.append(f"path to nothing: {path}")
    found += [f"points outside the repository: {m}" for m in OUTSIDE.findall(text)]
    return found


def test_the_documents_are_there():
    names = {p.relative_to(ROOT).as_posix() for p in doc_files()}
    for name in ("README.md", "CONTRIBUTING.md", "docs/README.md", "docs/usage.md", "docs/app.md"):
        assert name in names and (ROOT / name).is_file(), name
    for name in ("docs/design.md", "docs/robustness.md", "docs/results/README.md"):
        assert (ROOT / name).is_file(), name


def test_the_readme_fits_on_one_screen():
    lines = (ROOT / "README.md").read_text(encoding="utf-8").splitlines()
    assert len(lines) <= 150, len(lines)


@pytest.mark.parametrize("doc", doc_files(), ids=lambda p: p.relative_to(ROOT).as_posix())
def test_links_and_paths_stay_in_the_repository_and_exist(doc):
    assert not problems(doc), "\n".join(problems(doc))


def test_the_checker_catches_what_it_should(tmp_path, monkeypatch):
    """The rules above fail the cases they are there for (so a passing run means something)."""
    doc = ROOT / "docs" / "probe.md"
    monkeypatch.setattr(Path, "read_text", lambda self, encoding=None: SAMPLE if self == doc else "")
    found = problems(doc)
    assert "link leaves the repository: https://example.org/paper.pdf" in found
    assert "link leaves the repository: ../../shared/paper/x.txt" in found
    assert "link to nothing: img/nothing-here.png" in found
    assert "path to nothing: agents/no_such_module.py" in found
    assert "points outside the repository: DESIGN.md" in found
    assert not any("app.md" in f or "saves/runs" in f or "presets.py" in f for f in found), found


SAMPLE = """
[paper](https://example.org/paper.pdf) [shared](../../shared/paper/x.txt)
![missing](img/nothing-here.png) [ok](app.md) `agents/learning/presets.py`
`agents/no_such_module.py` `saves/runs/<maze>__<algo>/` see DESIGN.md
"""
