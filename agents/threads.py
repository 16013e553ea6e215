"""How many threads torch may use: one per process unless the user asks for more.

The networks here are tiny (2 -> 64 -> 64 -> 64 -> 8): a second intra-op thread adds
synchronisation and no speed, and on a busy machine OpenMP threads spinning against each
other once made a training 6.8x slower (docs/results/findings/speed.md). Every command sets the count here,
once, before it trains or tests; the environment variables make processes started from this
one (experiment workers, Ray tasks, test subprocesses) start with the same count.
"""

from __future__ import annotations

import os
import sys

DEFAULT_THREADS = 1
#: the variables OpenMP, MKL and OpenBLAS read when torch or numpy first loads
THREAD_VARIABLES = ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS")


def use_threads(count: int = DEFAULT_THREADS) -> None:
    """Give torch ``count`` intra-op threads in this process and in the processes it starts."""
    count = max(1, int(count))
    for name in THREAD_VARIABLES:
        os.environ[name] = str(count)
    torch = sys.modules.get("torch")  # torch already loaded: tell it too (it read the variable at import)
    if torch is not None and torch.get_num_threads() != count:
        torch.set_num_threads(count)


def inherited_threads() -> int:
    """The count a worker process was started with (``OMP_NUM_THREADS``; 1 when unset or bad)."""
    try:
        return max(1, int(os.environ.get("OMP_NUM_THREADS", DEFAULT_THREADS)))
    except ValueError:
        return DEFAULT_THREADS
