"""Argument types the commands share (argparse only, so building the parser stays cheap)."""

from __future__ import annotations

import argparse


def seed_arg(text: str) -> int:
    """``--seed``: a non-negative integer (gymnasium refuses negative seeds)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid seed {text!r}: use a non-negative integer") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"invalid seed {value}: use a non-negative integer")
    return value


def path_arg(text: str) -> str:
    """``--out``: a path that is not empty (``""`` would write into the current folder)."""
    if not text.strip():
        raise argparse.ArgumentTypeError("an empty path: name the file or folder to write")
    return text
