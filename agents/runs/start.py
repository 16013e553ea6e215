"""What a ``train --init-from RUN`` run starts from, kept inside its own folder.

The run folder RUN is read once, when the run starts: its ``carry.pt`` (or ``model.pt``) is
copied to ``DIR/start/`` beside a record of where it came from and its sha256
(``start/start.json``). A resume that has to start again (stopped before its first
checkpoint, or ``--restart``) starts from that copy, checked against its sha256, and needs
nothing outside the folder: a relative ``--init-from src`` resumed from another working
folder continued from that folder's ``src``, and a source replaced in between was used
without a word.

Everything about the source is checked before the run's folder is made (its settings, that
it is not still training, that its network fits this run's), so a refused ``--init-from``
leaves nothing in ``--out``.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

from agents.errors import AgentError
from agents.learning.algorithms import is_dqn
from agents.learning.network import layer_sizes
from agents.runs.folder import read_run_yaml
from agents.runs.jobs import start_from_folder
from agents.runs.lock import busy_error, lock_holder
from infra.fileio import atomic_write_all, read_input_bytes
from sim.env import observation_size

#: the folder inside a run that holds the copy of its start
START_DIR = "start"
#: what the copy is: the source's absolute path, the file's name and its sha256
START_RECORD = "start.json"
#: the largest start file copied (a carry with a large replay memory is some hundred MiB)
START_LIMIT = 4 << 30


def start_file(folder: Path) -> str:
    """The file a run folder hands on: ``carry.pt`` when it has one, else ``model.pt``."""
    return "carry.pt" if (Path(folder) / "carry.pt").is_file() else "model.pt"


def start_from_run(spec, folder: Path) -> None:
    """Make ``spec`` start from the run in ``folder`` (``train --init-from``): what it hands
    on, its name in ``run.yaml``, and it hands on in turn (``carry.pt``). Refused with one
    line when ``folder`` is no run of this algorithm, is still being trained (naming the
    process) or holds a network that does not fit this run's."""
    folder = Path(folder)
    try:
        config, _maze, _seed = read_run_yaml(folder)
        if config.algo != spec.config.algo:
            raise AgentError(f"{folder}: is a {config.algo} run; this run trains {spec.config.algo}")
        start_from_folder(spec, folder, str(folder))
    except AgentError:
        holder = lock_holder(folder)
        if holder is not None:  # still training: "model.pt: missing" hid the reason
            raise busy_error(folder, holder) from None
        raise
    check_start_fits(spec, folder)
    spec.keep_carry = True


def check_start_fits(spec, folder: Path) -> None:
    """Refuse a DQN-family start whose network has other shapes than this run's (another
    observation, maze size or width): found here, before anything is written, and not by
    the trainer once ``--out`` holds a ``run.yaml``."""
    if not is_dqn(spec.config.algo) or spec.start is None:
        return
    obs_dim = observation_size(spec.config.obs, spec.config.local_view, spec.maze.shape)
    expected = [
        s
        for fan_in, fan_out in layer_sizes(obs_dim, spec.config.hidden)
        for s in ((fan_in, fan_out), (1, fan_out))
    ]
    got = [tuple(t.shape) for t in spec.start.network["params"]]
    if got != expected:
        raise AgentError(
            f"{folder}: its network ({got[0][0] if got else '?'} inputs, width {got[0][1] if got else '?'}) does not fit "
            f"this run's ({obs_dim} inputs of '{spec.config.obs}' observations on a {spec.maze.rows}x{spec.maze.cols} "
            f"maze, width {spec.config.hidden}); start from a run with the same obs, maze size and hidden"
        )


def keep_start(spec, source: Path, out: Path) -> None:
    """Copy what ``spec`` starts from (``source``'s start file) into ``out/start/`` with its
    record, and start ``spec`` from the copy: the run and any resume of it start from the
    same bytes."""
    name = start_file(source)
    data = read_input_bytes(Path(source) / name, START_LIMIT)
    if len(data) > START_LIMIT:
        raise AgentError(f"{Path(source) / name}: larger than {START_LIMIT >> 30} GiB; not a start file")
    record = {"from": os.path.abspath(source), "file": name, "sha256": hashlib.sha256(data).hexdigest()}
    folder = Path(out) / START_DIR
    atomic_write_all(
        [(folder / name, data), (folder / START_RECORD, (json.dumps(record, indent=2) + "\n").encode())]
    )
    started_from = spec.started_from
    start_from_folder(spec, folder, started_from)
    _name_source(spec, started_from)
    check_start_fits(spec, folder / name)


def start_again(spec, out: Path) -> None:
    """``spec`` (a resumed run that recorded ``started_from``) starts from the copy kept in
    ``out/start/``, refused in one line when the copy is missing or not the file it was."""
    folder = Path(out) / START_DIR
    again = "train a new run with --init-from and another --out"
    try:
        record = json.loads(read_input_bytes(folder / START_RECORD, 1 << 16))
        name = record["file"]
        if name not in ("carry.pt", "model.pt"):
            raise ValueError(name)
        data = read_input_bytes(folder / name, START_LIMIT)
    except FileNotFoundError:
        raise AgentError(
            f"{folder}: missing; this run started from {spec.started_from} and its start was not kept, "
            f"so it cannot start again from the very same start: {again}"
        ) from None
    except (OSError, ValueError, KeyError, TypeError):
        raise AgentError(f"{folder / START_RECORD}: damaged; {again}") from None
    if hashlib.sha256(data).hexdigest() != record.get("sha256"):
        raise AgentError(
            f"{folder / name}: is not the start this run began from (its sha256 differs from "
            f"{START_RECORD}'s); {again}"
        )
    started_from = spec.started_from
    start_from_folder(spec, folder, started_from)
    _name_source(spec, started_from)
    check_start_fits(spec, folder / name)
    spec.keep_carry = True


def _name_source(spec, name: str) -> None:
    """The loaded start names the run it came from, not the ``start`` folder of its copy."""
    shown = Path(name).name
    if isinstance(spec.start, dict):
        if spec.start.get("source") == START_DIR:
            spec.start["source"] = shown
    elif spec.start is not None and spec.start.source == START_DIR:
        spec.start.source = shown
