# The app's former default agent (the "classroom" preset until it became the shipped seeing agent
# trained on the one maze: docs/results/classroom-seeing/, measured by its measure.py, as a study
# cannot start its runs from a given agent; DDQNA with the one-hot observation and the
# action mask, beyond the paper) on the 25 mazes the paper never saw (saves/mazes/classroom/: 20 generated 10x10
# mazes with one obstacle, generate seeds 9101-9120, and 5 painted by hand). One training seed,
# 2000 episodes, 100 greedy test episodes; the learning table puts astar-static (the blind
# shortest path, which cannot see the obstacles either) beside it on the same test seeds.
# classroom.yaml compares all four DDQNA variants on the same mazes (4x the cost).
format: ddqna-experiment/1
name: classroom-default
description: The app's default agent (DDQNA, onehot observation, action mask) on 25 mazes the paper never saw.
mazes:
  - saves/mazes/classroom/*.yaml
algos:
  - {algo: ddqna, grid: {obs: [onehot], action_mask: [true]}}
seeds: [1]
episodes: 2000
test_episodes: 100
tables: [algorithms]
stack: 8
