"""Where the program reads its shipped data and writes its own files: a checkout, and an
installed copy (``pip install .``), whose packages sit in site-packages and whose data sits in
the environment's ``share/ddqna-maze-lab``."""

from __future__ import annotations

import subprocess
import sysconfig
import tomllib
from pathlib import Path

from infra import paths

ROOT = Path(__file__).resolve().parent.parent


def test_a_checkout_reads_and_writes_in_itself():
    assert paths.is_checkout(ROOT)
    assert paths.data_root() == ROOT and paths.work_root() == ROOT
    assert (paths.data_root() / "saves" / "mazes" / "paper" / "env-01.yaml").is_file()


def _installed(tmp_path: Path, monkeypatch) -> Path:
    """Pretend the packages were installed into ``tmp_path/site`` and the data into ``tmp_path/env``."""
    site = tmp_path / "site"
    (site / "sim").mkdir(parents=True)
    data = tmp_path / "env" / "share" / paths.DATA_DIR_NAME
    (data / "saves" / "mazes" / "paper").mkdir(parents=True)
    monkeypatch.setattr(paths, "CODE_ROOT", site)
    real_get_path = sysconfig.get_path
    monkeypatch.setattr(
        paths.sysconfig,
        "get_path",
        lambda name: str(tmp_path / "env") if name == "data" else real_get_path(name),
    )
    return data


def test_an_installed_copy_reads_its_data_folder_and_writes_in_the_current_folder(tmp_path, monkeypatch):
    data = _installed(tmp_path, monkeypatch)
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    assert not paths.is_checkout()
    assert paths.data_root() == data
    assert paths.work_root() == work  # never site-packages


def test_an_installed_copy_without_its_data_falls_back_to_the_code_folder(tmp_path, monkeypatch):
    data = _installed(tmp_path, monkeypatch)
    (data / "saves" / "mazes" / "paper").rmdir()
    (data / "saves" / "mazes").rmdir()
    assert paths.installed_data_root() is None or paths.installed_data_root() != data
    assert paths.data_root() in {tmp_path / "site", paths.installed_data_root()}


def test_the_package_installs_every_folder_of_shipped_data():
    """``pyproject.toml``'s data files name each folder the program reads (a maze folder added
    to ``saves/mazes/`` without its line would be missing from an installed copy)."""
    data_files = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["data-files"]
    listed = subprocess.run(
        ["git", "ls-files", "saves/mazes", "saves/agents", "assets/experiments"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
    ).stdout.split()
    folders = {str(Path(name).parent) for name in listed if not name.endswith(".keep")}
    assert folders, "no shipped data found"
    for folder in sorted(folders):
        target = f"share/{paths.DATA_DIR_NAME}/{folder}"
        assert target in data_files, f"pyproject.toml's data-files lack {target}"
        patterns = data_files[target]
        assert any(Path(pattern).parent.as_posix() == folder for pattern in patterns), patterns
        installed = {p.name for pattern in patterns for p in ROOT.glob(pattern)}
        assert {Path(n).name for n in listed if str(Path(n).parent) == folder} <= installed
