"""Is the +50 Bellman residual of the self-loop a dropout artefact? Training fits the dropout-ON
output (mean over masks) to y, acting uses the dropout-OFF output. For the final networks of a tag,
compare, at the loop cell and its neighbours, Q without dropout with the mean of Q over 20000
dropout masks (p = 26/256, inverted scaling, as agents.learning.network.dropout_masks)."""
import sys, numpy as np, torch
torch.set_num_threads(1)
from agents.learning.ddqn import greedy_q_network
from agents.learning.network import q_forward
NAMES = "N NE E SE S SW W NW".split()
tag = sys.argv[1]
cases = [("env-07_s0", (6, 9)), ("env-03_s0", (3, 7)), ("env-04_s1", (3, 6)), ("env-01_s0", None), ("env-06_s0", None)]
rng = np.random.default_rng(0)
for case, cell in cases:
    params = greedy_q_network(torch.load(f"diag/out/{tag}_{case}.pt", weights_only=True))
    if params[0].shape[1] != 2:
        print(case, "not a position network"); continue
    cells = [(r, c) for r in range(10) for c in range(10)]
    x = torch.tensor([[r / 9, c / 9] for r, c in cells], dtype=torch.float32)[None]
    with torch.no_grad():
        q0 = q_forward(params, x)[0].numpy()
        n, acc = 2000, np.zeros_like(q0)
        for _ in range(10):
            xs = x.expand(n, -1, -1).reshape(1, n * 100, 2)
            masks = [torch.from_numpy((rng.integers(256, size=(1, n * 100, 64)) >= 26).astype(np.float32) * (256 / 230)) for _ in range(3)]
            acc += q_forward(params, xs, masks)[0].numpy().reshape(n, 100, 8).mean(0)
        qd = acc / 10
    diff = qd - q0
    print(f"{case}: mean over all cells/actions of (E_dropout Q - Q_nodrop) = {diff.mean():+.1f}, mean |.| = {np.abs(diff).mean():.1f}")
    if cell:
        i = cells.index(cell)
        print("   loop cell", cell, "Q no-drop :", " ".join(f"{NAMES[a]} {q0[i, a]:6.1f}" for a in range(8)))
        print("   loop cell", cell, "Q drop-avg:", " ".join(f"{NAMES[a]} {qd[i, a]:6.1f}" for a in range(8)))
