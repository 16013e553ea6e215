# What the paper leaves unspecified: DDQNA's network width and Adam learning rate (ours:
# 64 units, 3e-3), one at a time, under the paper's protocol (Section 4.1, as paper.yaml) on
# environments 1-8, 2000 training episodes and 100 test episodes per maze, 3 seeds a cell.
# The default cell (hidden 64, learning rate 3e-3) is paper.yaml's DDQNA cell, seeds 0-2.
format: ddqna-experiment/1
name: sensitivity
description: DDQNA's unspecified settings — hidden width 128 and 256, learning rate 1e-3 and 3e-4 — under the paper's protocol on environments 1–8.
protocol: sequential
mazes:
  - saves/mazes/paper/env-01.yaml
  - saves/mazes/paper/env-02.yaml
  - saves/mazes/paper/env-03.yaml
  - saves/mazes/paper/env-04.yaml
  - saves/mazes/paper/env-05.yaml
  - saves/mazes/paper/env-06.yaml
  - saves/mazes/paper/env-07.yaml
  - saves/mazes/paper/env-08.yaml
algos:
  - {algo: ddqna, grid: {hidden: [128, 256]}}
  - {algo: ddqna, grid: {learning_rate: [0.001, 0.0003]}}
seeds: 3
episodes: 2000
test_episodes: 100
tables: [algorithms]
stack: 8
