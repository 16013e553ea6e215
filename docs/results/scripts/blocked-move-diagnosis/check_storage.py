"""Defect check (no learning): does the replay hold exactly what the env did, for self-loops too?
Random actions (epsilon 1), learning_starts huge so no gradient step; compares every stored row
with the step's StepResult, and recomputes the self-loop reward from the episode's visit counts."""
import numpy as np, torch
torch.set_num_threads(1)
from sim.maze import Maze
from agents.learning.config import AgentConfig
from agents.learning.trainer import Trainer
maze = Maze.load("saves/mazes/paper/env-07.yaml")
cfg = AgentConfig.for_algo("ddqna", learning_starts=10**9, episodes=30, epsilon_decay=1.0)
t = Trainer.single(maze, cfg, seed=0)
R, C = maze.shape
rows, visits = [], {maze.start: 1}
while not t.finished and len(rows) < 5000:
    res = t.step()[0]
    if res.blocked:
        n = visits[res.cell_before]
        expect = -100.0 if res.reason == "dynamic" else -5.0 - 20.0 * n
    else:
        expect = None
    if res.reason is None or res.reason == "max_steps":
        visits[res.cell_after] = visits.get(res.cell_after, 0) + 1
    rows.append((res, expect))
    if res.episode_done:
        visits = {maze.start: 1}
rp = t.replay
bad = 0; loops = 0; loop_ok = 0; term_loops = 0
for i, (res, expect) in enumerate(rows):
    o, no = rp.obs[0, i], rp.next_obs[0, i]
    cb = (round(o[0] * (R - 1)), round(o[1] * (C - 1))); ca = (round(no[0] * (R - 1)), round(no[1] * (C - 1)))
    ok = cb == res.cell_before and rp.actions[0, i] == res.action and np.isclose(rp.rewards[0, i], res.reward)
    ok &= rp.terminated[0, i] == float(res.reason in ("goal", "dynamic"))
    if res.reason not in ("goal", "dynamic"):
        ok &= ca == res.cell_after
    bad += not ok
    if res.blocked and res.reason != "dynamic":
        loops += 1
        loop_ok += bool(np.array_equal(o, no) and rp.terminated[0, i] == 0 and np.isclose(rp.rewards[0, i], expect))
    if res.blocked and res.reason == "dynamic":
        term_loops += 1
print(f"steps checked {len(rows)}, mismatching rows {bad}; blocked (self-loop) steps {loops}, "
      f"stored exactly (obs==next_obs, terminated 0, reward -5-20n) {loop_ok}; blocked then hit by obstacle {term_loops}")
rw = [rp.rewards[0, i] for i, (r, e) in enumerate(rows) if r.blocked and r.reason != 'dynamic']
vals, cnt = np.unique(rw, return_counts=True)
print("self-loop rewards in replay (random policy):", dict(zip(vals.tolist(), cnt.tolist())))
