# The classroom default before it took the action mask too: committed as docs/results/classroom-onehot/
# (made under the name classroom-default, with this grid, before the change).
# The app's default agent (the "classroom" preset: DDQNA with the one-hot observation, beyond
# the paper) on the 25 mazes the paper never saw (saves/mazes/classroom/: 20 generated 10x10
# mazes with one obstacle, generate seeds 9101-9120, and 5 painted by hand). One training seed,
# 2000 episodes, 100 greedy test episodes; the learning table puts astar-static (the blind
# shortest path, which cannot see the obstacles either) beside it on the same test seeds.
# classroom.yaml compares all four DDQNA variants on the same mazes (4x the cost).
format: ddqna-experiment/1
name: classroom-onehot
description: DDQNA with the onehot observation alone (the classroom default before the action mask) on the 25 classroom mazes.
mazes:
  - saves/mazes/classroom/*.yaml
algos:
  - {algo: ddqna, grid: {obs: [onehot]}}
seeds: [1]
episodes: 2000
test_episodes: 100
tables: [algorithms]
stack: 8
