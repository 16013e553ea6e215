"""The agents shipped with the app, under ``saves/agents/``: a run folder each, holding only
``run.yaml`` (its settings) and ``model.pt`` (its network, tensors only), made by
``make seeing-agent``. Commands and the app reach them by name (``test seeing-agent ...``)."""

from __future__ import annotations

from pathlib import Path

from agents.errors import AgentError
from agents.learning.config import AgentConfig
from agents.learning.presets import PRESET_STARTS, preset_config
from infra.confine import shipping
from infra.fileio import atomic_write_all
from infra.paths import data_root

#: Where the shipped agents live (next to the example mazes: the checkout, or the installed data).
SHIPPED_DIR = data_root() / "saves" / "agents"

#: Name on the command line -> folder under ``SHIPPED_DIR``.
SHIPPED_AGENTS = {"seeing-agent": "seeing-10x10"}

#: The pre-trained seeing agent: a local-observation DDQNA trained on 5000 random 10x10 mazes.
SEEING_AGENT = SHIPPED_DIR / SHIPPED_AGENTS["seeing-agent"]


def shipped_agent_dir(name: str) -> Path | None:
    """The folder of the shipped agent called ``name``, or None when no shipped agent has that name."""
    folder = SHIPPED_AGENTS.get(name)
    return None if folder is None else SHIPPED_DIR / folder


def is_shipped(path: str | Path) -> bool:
    """True when ``path`` is (inside) a shipped agent's folder: tests write their results elsewhere."""
    try:
        Path(path).resolve().relative_to(SHIPPED_DIR.resolve())
    except ValueError:
        return False
    return True


def ship(run_dir: str | Path, name: str = "seeing-agent") -> Path:
    """Copy a finished run's ``run.yaml`` and ``model.pt`` (nothing else: no checkpoint, replay or
    metrics) into the shipped agent ``name``'s folder, both files or neither; the run is loaded
    first, so a run that would not load is refused with its one-line ``AgentError``."""
    from agents.runs.folder import load_run  # torch: the app's wording imports this module without it

    run_dir = Path(run_dir)
    if name not in SHIPPED_AGENTS:
        raise AgentError(f"{name}: not a shipped agent ({', '.join(SHIPPED_AGENTS)})")
    load_run(run_dir)
    target = SHIPPED_DIR / SHIPPED_AGENTS[name]
    with shipping():  # the one writer of the shipped folders, read-only to every command
        target.mkdir(parents=True, exist_ok=True)
        atomic_write_all([(target / f, (run_dir / f).read_bytes()) for f in ("run.yaml", "model.pt")])
    return target


def preset_start(name: str | None) -> Path | None:
    """The folder of the shipped agent a run of preset ``name`` starts from (None: from scratch)."""
    start = PRESET_STARTS.get(name or "")
    return None if start is None else shipped_agent_dir(start)


def start_of(config: AgentConfig) -> Path | None:
    """The shipped agent a one-maze run with ``config`` starts from: that of the preset whose
    network it has (algorithm, observation, view and width: the classroom preset's, whatever its
    other settings), or None (a network of another shape trains from scratch)."""
    network = ("algo", "obs", "local_view", "hidden")
    for name in PRESET_STARTS:
        preset = preset_config(name)
        if all(getattr(config, k) == getattr(preset, k) for k in network):
            return preset_start(name)
    return None


def main(argv: list[str] | None = None) -> int:
    """``python -m agents.runs.shipped RUN_DIR [--name seeing-agent]``: ship a trained run."""
    import argparse
    import sys

    parser = argparse.ArgumentParser(prog="python -m agents.runs.shipped", description=main.__doc__)
    parser.add_argument("run_dir", help="a finished run folder (run.yaml and model.pt)")
    parser.add_argument("--name", default="seeing-agent", choices=sorted(SHIPPED_AGENTS))
    args = parser.parse_args(argv)
    try:
        target = ship(args.run_dir, args.name)
    except AgentError as exc:  # bad input: one line on stderr, exit 2, as the commands do
        print(f"error: {exc}", file=sys.stderr)
        return 2
    size = sum(f.stat().st_size for f in target.iterdir())
    print(f"shipped {args.run_dir} as {args.name}: {target} ({size / 1024:.0f} KiB)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
