"""Usage: python docs/results/scripts/speed/qforward_ab.py OLD_CHECKOUT NEW_CHECKOUT

A/B: old and new q_forward (forward + backward of one stacked minibatch), alternated in one process."""

import importlib.util
import sys
import time

import torch

OLD, NEW = sys.argv[1], sys.argv[2]  # two checkouts: the old code and the new
sys.path.insert(0, NEW)

torch.set_num_threads(1)


def load(root, tag):
    spec = importlib.util.spec_from_file_location(f"network_{tag}", f"{root}/agents/learning/network.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


mods = {"old": load(OLD, "old"), "new": load(NEW, "new")}
for K in (8, 24):
    params = mods["new"].stack_params([mods["new"].init_run_params(2, 64, s) for s in range(K)])
    params = [p.requires_grad_() for p in params]
    x = torch.rand(K, 32, 2)
    res = {"old": [], "new": []}
    for rep in range(9):
        for name in ("old", "new") if rep % 2 else ("new", "old"):
            f = mods[name].q_forward
            n = 400
            t = time.perf_counter()
            for _ in range(n):
                q = f(params, x)
                q.sum().backward()
                with torch.no_grad():
                    f(params, x)
                    f(params, x)
            res[name].append((time.perf_counter() - t) / n * 1e6)
    med = {k: sorted(v)[len(v) // 2] for k, v in res.items()}
    print(
        {
            "K": K,
            "us_old": round(med["old"]),
            "us_new": round(med["new"]),
            "ratio_old_over_new": round(med["old"] / med["new"], 2),
        }
    )
