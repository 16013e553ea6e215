"""Usage: python docs/results/scripts/speed/replay_ab.py OLD_CHECKOUT NEW_CHECKOUT

A/B: the old and the new StackedReplayBuffer, add + sample, alternated in one process."""

import importlib.util
import sys
import time

import numpy as np

OLD, NEW = sys.argv[1], sys.argv[2]  # two checkouts: the old code and the new
sys.path.insert(0, NEW)


def load(root):
    spec = importlib.util.spec_from_file_location(f"replay_{len(root)}", f"{root}/agents/learning/replay.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


mods = {"old": load(OLD), "new": load(NEW)}
K, cap, d, B = 24, 20000, 2, 32


def bufs():
    out = {}
    for name, m in mods.items():
        b = m.StackedReplayBuffer(K, cap, d)
        r = np.random.default_rng(0)
        for _ in range(5000):
            b.add(
                r.random((K, d), dtype=np.float32),
                r.integers(0, 8, K),
                r.random(K, dtype=np.float32),
                r.random((K, d), dtype=np.float32),
                r.random(K) < 0.01,
            )
        out[name] = b
    return out


b = bufs()
rngs = [np.random.default_rng(i) for i in range(K)]
obs = np.zeros((K, d), np.float32)
act = np.zeros(K, np.int64)
rew = np.zeros(K, np.float32)
term = np.zeros(K, bool)
res = {"old": [], "new": []}
for rep in range(7):
    for name in ("old", "new") if rep % 2 else ("new", "old"):
        buf = b[name]
        n = 3000
        t = time.perf_counter()
        for _ in range(n):
            buf.add(obs, act, rew, obs, term)
            buf.sample(rngs, B)
        res[name].append((time.perf_counter() - t) / n * 1e6)
med = {k: sorted(v)[len(v) // 2] for k, v in res.items()}
print(
    {
        "K": K,
        "us_per_add_sample_old": round(med["old"], 1),
        "us_per_add_sample_new": round(med["new"], 1),
        "ratio_old_over_new": round(med["old"] / med["new"], 2),
    }
)
