"""Greedy path of a saved network on the static maze (no obstacles), from the start; stops on a repeat."""
import sys, numpy as np, torch
torch.set_num_threads(1)
from agents.learning.ddqn import greedy_q_network
from agents.learning.network import q_forward
from sim.maze import Maze
from sim.env import MazeEnv
from sim.moves import classify_move, move_target, BLOCKED
NAMES = "N NE E SE S SW W NW".split()
tag, case, obs = sys.argv[1], sys.argv[2], sys.argv[3]
maze = Maze.load(f"saves/mazes/paper/{case.split('_')[0]}.yaml")
params = greedy_q_network(torch.load(f"diag/out/{tag}_{case}.pt", weights_only=True))
R, C = maze.shape
def ob(cell):
    if obs == "onehot":
        v = np.zeros(R * C, np.float32); v[cell[0] * C + cell[1]] = 1; return v
    return np.array([cell[0] / (R - 1), cell[1] / (C - 1)], np.float32)
cell, path, seen = maze.start, [], set()
walls = maze.walls.tolist()
for _ in range(40):
    q = q_forward(params, torch.from_numpy(ob(cell))[None, None])[0, 0].detach().numpy()
    a = int(q.argmax()); blocked = classify_move(walls, cell, a) in BLOCKED
    path.append(f"{cell}{NAMES[a]}{'(blocked)' if blocked else ''}")
    if blocked or cell == maze.goal: break
    cell = move_target(cell, a)
    if cell == maze.goal: path.append(f"{cell}=goal"); break
print(tag, case, " ".join(path))
