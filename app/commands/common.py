"""Helpers shared by the commands: loading mazes and building configs from arguments."""

from __future__ import annotations

from collections import deque
from pathlib import Path
from typing import Any

from agents.learning.config import DEFAULT_ALGO, AgentConfig, parse_overrides
from agents.learning.presets import preset_settings
from agents.runs.folder import RUNS_ROOT, run_name
from app.commands import UserError


def config_from_args(args) -> AgentConfig:
    """The run's AgentConfig: the algorithm's defaults, then ``--preset``, then the ``--config``
    file, then ``--set`` and the flags. An explicit flag wins over the file, the file over the
    preset, the preset over the defaults: a file that says ``algo: ddqn`` trains DDQN unless
    ``--algo`` says otherwise."""
    preset = preset_settings(args.preset) if getattr(args, "preset", None) else {}
    overrides: dict[str, Any] = parse_overrides(args.set)
    flags = {"episodes": args.episodes, "obs": getattr(args, "obs", None), "algo": args.algo}
    both = [key for key, value in flags.items() if value is not None and key in overrides]
    if both:  # one of the two was silently dropped (even a value refused alone, episodes=abc)
        key = both[0]
        raise UserError(
            f"--{key} {flags[key]} and --set {key}={overrides[key]} both set {key}: give only one of them"
        )
    if args.episodes is not None:
        overrides["episodes"] = args.episodes
    if getattr(args, "obs", None):
        overrides["obs"] = args.obs
    if args.algo is not None:
        overrides["algo"] = args.algo
    if args.config:
        return AgentConfig.from_yaml(args.config, under=preset, **overrides)
    settings = {**preset, **overrides}
    return AgentConfig.for_algo(settings.pop("algo", DEFAULT_ALGO), **settings)


def default_run_dir(maze_name: str, algo: str, seed: int) -> Path:
    """``saves/runs/<maze>__<algo>__<seed>__<time>``."""
    return RUNS_ROOT / run_name(maze_name, algo, seed)


class EpisodeProgress:
    """tqdm bar over episodes with goal rate over the last 100, epsilon and steps/s."""

    def __init__(self, total: int, desc: str, disable: bool = False):
        from tqdm import tqdm

        self.bar = tqdm(total=total, desc=desc, unit="ep", disable=disable, dynamic_ncols=True)
        self.last = deque(maxlen=100)
        self.steps = 0

    def __call__(self, _index: int, record: dict[str, Any]) -> None:
        """Advance by one finished episode."""
        self.last.append(record["reason"] == "goal")
        self.steps += record["steps"]
        elapsed = self.bar.format_dict.get("elapsed") or 1e-9
        eps = record.get("epsilon")
        self.bar.set_postfix_str(
            f"goal100={100 * sum(self.last) / len(self.last):.0f}% "
            + (f"eps={eps:.3f} " if eps is not None else "")
            + f"steps/s={self.steps / elapsed:.0f}",
            refresh=False,
        )
        self.bar.update(1)

    def close(self) -> None:
        """Finish the bar."""
        self.bar.close()
