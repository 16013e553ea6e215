"""Tables for DIAGNOSIS.md from diag/out/TAG_*.npz + TAG.json.
Usage: analyze.py TAG case [cell action]   (cell 'r,c'; default: the most frequent test loop cell
and the final greedy action there)."""
import json, sys
import numpy as np
from sim.maze import Maze
from sim.env import MazeEnv
NAMES = "N NE E SE S SW W NW".split()
tag, case = sys.argv[1], sys.argv[2]
js = json.load(open(f"diag/out/{tag}.json"))["results"][case]
OBS_T = json.load(open(f"diag/out/{tag}.json")).get("extra", {}).get("obs_transform")
d = np.load(f"diag/out/{tag}_{case.replace(':','_s')}.npz")
maze = Maze.load(f"saves/mazes/paper/{case.split(':')[0]}.yaml")
env = MazeEnv(maze)
if len(sys.argv) > 3:
    cell = tuple(int(x) for x in sys.argv[3].split(","))
else:
    cell = eval(max(js["loops"], key=js["loops"].get)) if js["loops"] else None
print(f"## {tag} {case}: test goal rate {js['goal_rate']}, masked {js['masked_goal_rate']}, ends {js['end_reasons']}, loop cells {js['loops']}")
if cell is None:
    sys.exit()
r, c = cell
mask = env.action_mask(cell)
a_star = env.guidance.action(cell)
a_b = int(sys.argv[4]) if len(sys.argv) > 4 else int(d["final_qo"][r, c].argmax())
print(f"cell {cell}, repeated move {NAMES[a_b]} (allowed by static mask: {bool(mask[a_b])}), A* move {NAMES[a_star]}, allowed: {[NAMES[i] for i in range(8) if mask[i]]}")
print("| episode | eps | Q(blocked) | best allowed (move) | Q(A*) | argmax | y self-loop | Q-y | stored loops here / all loops / replay | stored (cell, any a) | sampled loops here (cum) |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
gamma = 0.99
for i in range(len(d["episode"])):
    qo, qt = d["qo"][i][r, c], d["qt"][i][r, c]
    allowed = np.where(mask == 1, qo, -np.inf); ba = int(allowed.argmax())
    nl = d["stored_loop"][i][r, c, a_b]
    rbar = d["loop_rsum"][i][r, c, a_b] / nl if nl else -25.0
    y = rbar + gamma * qt[int(qo.argmax())]
    print(f"| {d['episode'][i]} | {d['eps'][i]:.3f} | {qo[a_b]:.1f} | {qo[ba]:.1f} ({NAMES[ba]}) | {qo[a_star]:.1f} | {NAMES[int(qo.argmax())]} | {y:.1f} (r̄ {rbar:.0f}) | {qo[a_b]-y:+.1f} | {nl} / {d['loop_total'][i]} / {d['replay_size'][i]} | {d['stored'][i][r, c].sum()} | {d['tally_loop'][i][r, c, a_b]} |")
qf = d["final_qo"][r, c]
print("final Q at cell:", " ".join(f"{NAMES[i]}{'' if mask[i] else '*'} {qf[i]:.1f}" for i in range(8)), "(* = blocked)")
print("final cumulative samples: loops at (cell, move)", d["final_tally_loop"][r, c, a_b], "of all sampled loops", d["final_tally_loop"].sum(),
      "| all samples at cell", d["final_tally"][r, c].sum(), "of", d["final_tally"].sum())
# neighbours: Q of the same move at the 8 neighbours, and whether it is allowed there
print("same move at the neighbours (final Q of move, best Q there, move allowed):")
for dr in (-1, 0, 1):
    line = []
    for dc in (-1, 0, 1):
        rr, cc = r + dr, c + dc
        if 0 <= rr < maze.rows and 0 <= cc < maze.cols and not maze.walls[rr, cc]:
            m = env.action_mask((rr, cc)); q = d["final_qo"][rr, cc]
            line.append(f"({rr},{cc}) {q[a_b]:7.1f}/{q.max():7.1f}{'' if m[a_b] else ' X'}")
        else:
            line.append(f"({rr},{cc})     wall      ")
    print("   " + " | ".join(line))
