"""``train``'s settings: an explicit flag wins over the ``--config`` file, the file over the defaults."""

from __future__ import annotations

import argparse

from app.commands.common import config_from_args


def _args(tmp_path, text: str | None, **flags) -> argparse.Namespace:
    config = None
    if text is not None:
        config = tmp_path / "settings.yaml"
        config.write_text(text)
    base = {
        "set": [],
        "episodes": None,
        "obs": None,
        "algo": None,
        "config": None if config is None else str(config),
    }
    return argparse.Namespace(**{**base, **flags})


def test_the_files_algorithm_wins_over_the_default(tmp_path):
    config = config_from_args(_args(tmp_path, "algo: ddqn\n"))
    assert config.algo == "ddqn" and config.reward == "standard" and config.guidance_p == 0.0


def test_an_explicit_flag_wins_over_the_file(tmp_path):
    config = config_from_args(_args(tmp_path, "algo: ddqn\nepisodes: 30\n", algo="ddqna", episodes=12))
    assert (config.algo, config.reward, config.guidance_p, config.episodes) == ("ddqna", "shaped", 0.5, 12)
    assert config_from_args(_args(tmp_path, "episodes: 30\n")).episodes == 30


def test_no_file_and_no_flag_is_ddqna(tmp_path):
    assert config_from_args(_args(tmp_path, None)).algo == "ddqna"
