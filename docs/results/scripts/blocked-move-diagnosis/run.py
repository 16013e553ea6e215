"""Instrumented DDQNA training: K (maze, seed) runs in ONE process (stacked Trainer, 1 thread).

Every `--every` episodes per run it snapshots: the online and target Q tables over all free
cells, per (cell, action) counts of stored transitions and of stored self-loops (next_obs == obs)
in the replay, and the cumulative per (cell, action) minibatch sample counts.
At the end: 100 greedy test episodes (seed 0) plain and with the static action mask.
Usage: PYTHONPATH=. .venv/bin/python diag/run.py TAG '{"cfg overrides"}' env-07:0 env-03:0 ...
"""
import json, sys, time
import numpy as np, torch
torch.set_num_threads(1)
from sim.maze import Maze
from agents.learning.config import AgentConfig
from agents.learning.trainer import Trainer
from agents.runs.evaluate import evaluate
from agents.learning.policy import QPolicy
from agents.learning.replay import ReplaySample

tag, overrides, cases = sys.argv[1], json.loads(sys.argv[2]), sys.argv[3:]
extra = overrides.pop("_extra", {})
EVERY = int(extra.get("every", 100))
# optional beyond-paper observation transform (monkeypatched into sim.env, so training AND
# evaluate() see it): "scale" = [row, col] in cells (neighbours differ by 1.0, not ~0.11);
# "onehot" = one-hot of the cell (R*C inputs, no generalisation between cells by the input)
import sim.env as _senv
OBS_T = extra.get("obs_transform")
if OBS_T:
    _orig_pos = _senv.position_observation
    def _pos(cell, shape):
        rows, cols = shape
        if OBS_T == "scale":
            return np.array([cell[0], cell[1]], np.float32)
        v = np.zeros(rows * cols, np.float32); v[cell[0] * cols + cell[1]] = 1.0
        return v
    _senv.position_observation = _pos
mazes = [Maze.load(f"saves/mazes/paper/{c.split(':')[0]}.yaml") for c in cases]
seeds = [int(c.split(':')[1]) for c in cases]
cfg = AgentConfig.for_algo("ddqna", **overrides)
t = Trainer([m for m in mazes], [cfg] * len(cases), seeds)
K = len(cases)
R, C = mazes[0].rows, mazes[0].cols
assert all(m.shape == (R, C) for m in mazes)

# ---- sample tallies: wrap replay.sample (run index = stack slot -> run via t.active)
tally = np.zeros((K, R, C, 8), np.int64)        # all sampled transitions
tally_loop = np.zeros((K, R, C, 8), np.int64)   # sampled self-loops
orig_sample = t.replay.sample
def cell_of(obs):
    if OBS_T == "onehot":
        i = obs.argmax(-1); return i // C, i % C
    if OBS_T == "scale":
        return np.rint(obs[..., 0]).astype(int), np.rint(obs[..., 1]).astype(int)
    return np.rint(obs[..., 0] * (R - 1)).astype(int), np.rint(obs[..., 1] * (C - 1)).astype(int)
LOOP_SHARE = float(extra.get("loop_share", 0.0))  # beyond paper: this share of each minibatch from stored self-loops
loop_rng = np.random.default_rng(12345)
is_loop = np.zeros((K, cfg.replay_size), bool)   # by run index, kept in step with the ring
orig_add = t.replay.add
def add(obs, actions, rewards, next_obs, terminated, next_masks=None):
    i = t.replay.position
    is_loop[t.active, i] = np.all(obs == next_obs, axis=1) & (terminated == 0)
    orig_add(obs, actions, rewards, next_obs, terminated, next_masks)
t.replay.add = add
def sample(rngs, batch_size):
    b = orig_sample(rngs, batch_size)
    if LOOP_SHARE:
        m = int(round(LOOP_SHARE * batch_size)); rp = t.replay; n = rp.size
        for slot, run in enumerate(t.active):
            li = np.flatnonzero(is_loop[run, :n])
            if len(li):
                pick = li[loop_rng.integers(len(li), size=m)]
                for name in ("obs", "actions", "rewards", "next_obs", "terminated", "next_mask"):
                    getattr(b, name)[slot, :m] = getattr(rp, name)[slot, pick]
    r, c = cell_of(b.obs)
    loop = np.all(b.obs == b.next_obs, axis=2)
    for slot, run in enumerate(t.active):
        np.add.at(tally[run], (r[slot], c[slot], b.actions[slot]), 1)
        np.add.at(tally_loop[run], (r[slot][loop[slot]], c[slot][loop[slot]], b.actions[slot][loop[slot]]), 1)
    return b
t.replay.sample = sample

cells = np.array([(r, c) for r in range(R) for c in range(C)])
obs_all = np.stack([_senv.position_observation(tuple(x), (R, C)) for x in cells]).astype(np.float32)
snaps = {k: [] for k in range(K)}
from agents.learning.network import q_forward

def snapshot(run):
    slot = t.active.index(run)
    with torch.no_grad():
        x = torch.from_numpy(obs_all)[None]
        qo = q_forward([p[slot:slot+1] for p in t.learner.params], x)[0].numpy().reshape(R, C, 8)
        qt = q_forward([p[slot:slot+1] for p in t.learner.target], x)[0].numpy().reshape(R, C, 8)
    n = t.replay.size
    o, no, a, rw, te = t.replay.obs[slot, :n], t.replay.next_obs[slot, :n], t.replay.actions[slot, :n], t.replay.rewards[slot, :n], t.replay.terminated[slot, :n]
    r, c = cell_of(o)
    loop = np.all(o == no, axis=1) & (te == 0)
    stored = np.zeros((R, C, 8), np.int64); np.add.at(stored, (r, c, a), 1)
    stored_loop = np.zeros((R, C, 8), np.int64); np.add.at(stored_loop, (r[loop], c[loop], a[loop]), 1)
    loop_rsum = np.zeros((R, C, 8)); np.add.at(loop_rsum, (r[loop], c[loop], a[loop]), rw[loop])
    st = t.runs[run]
    snaps[run].append(dict(episode=st.episode, updates=st.updates, eps=st.epsilon, qo=qo, qt=qt, stored=stored,
                           stored_loop=stored_loop, loop_rsum=loop_rsum, replay_size=n, loop_total=int(loop.sum()),
                           tally=tally[run].copy(), tally_loop=tally_loop[run].copy()))

t0 = time.time()
hist = {k: [] for k in range(K)}
while not t.finished:
    for res in t.step():
        if res.episode_done:
            hist[res.run].append(res.record)
            ep = t.runs[res.run].episode
            if ep % EVERY == 0 and not res.run_finished:
                snapshot(res.run)
            if ep % 500 == 0:
                print(f"{time.time()-t0:.0f}s {cases[res.run]} ep {ep}", flush=True)
    # snapshot at the very end is taken from final weights below
print("train seconds", time.time() - t0, flush=True)

out = {}
for k, case in enumerate(cases):
    w = t.weights(k)
    # final snapshot from final weights (target net of a finished run is gone; use online)
    pol = QPolicy(w)
    qo = pol.q_values(obs_all).reshape(R, C, 8)
    ev = evaluate(pol, mazes[k], episodes=100, seed=0, algo="ddqna", reward="shaped", **cfg.env_options())
    evm = evaluate(QPolicy(w, use_mask=True), mazes[k], episodes=100, seed=0, algo="ddqna", reward="shaped", **cfg.env_options(), record_paths=False)
    # find loops in failing episodes: cells where the agent stayed >= 3 steps in a row
    loops = {}
    for e in ev.episodes:
        p = [tuple(x) for x in e["path"]]
        run_len = 1
        for i in range(1, len(p)):
            run_len = run_len + 1 if p[i] == p[i-1] else 1
            if run_len == 3:
                loops[str(p[i])] = loops.get(str(p[i]), 0) + 1
    s = ev.summary
    out[case] = dict(goal_rate=s["goal_rate"], end_reasons=s["end_reasons"], masked_goal_rate=evm.summary["goal_rate"], loops=loops)
    print(case, out[case], flush=True)
    np.savez_compressed(f"diag/out/{tag}_{case.replace(':','_s')}.npz",
                        **{f"{key}": np.array([sn[key] for sn in snaps[k]]) for key in snaps[k][0]},
                        final_qo=qo, final_tally=tally[k], final_tally_loop=tally_loop[k],
                        train_reasons=np.array([h["reason"] for h in hist[k]]), train_steps=np.array([h["steps"] for h in hist[k]]))
    torch.save(w, f"diag/out/{tag}_{case.replace(':','_s')}.pt")
json.dump(dict(tag=tag, overrides=overrides, extra=extra, results=out), open(f"diag/out/{tag}.json", "w"), indent=1)
