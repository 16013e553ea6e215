# Which DDQNA variant should the app train by default? Mazes the paper never saw: 20 generated
# 10x10 mazes with one obstacle (generate seeds 9101-9120) and 5 painted by hand (rooms, a
# corridor, a spiral, islands, a U-turn; 10x10 to 12x12). One training seed per maze, 2000
# episodes, 100 greedy test episodes; the learning table puts astar-static (the blind shortest
# path) beside them on the same mazes and test seeds.
format: ddqna-experiment/1
name: classroom
description: DDQNA variants on 25 mazes the paper never saw (20 generated, 5 painted).
mazes:
  - saves/mazes/classroom/*.yaml
algos:
  - ddqna
  - {algo: ddqna, grid: {action_mask: [true]}}
  - {algo: ddqna, grid: {obs: [onehot]}}
  - {algo: ddqna, grid: {obs: [onehot], action_mask: [true]}}
seeds: [1]
episodes: 2000
test_episodes: 100
tables: [algorithms]
stack: 8
