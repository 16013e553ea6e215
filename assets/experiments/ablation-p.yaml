# Tables 2 and 3 of the paper: DDQNA with the A* probability p in {0.25, 0.5, 0.75} on
# environments 1-8, 2000 training episodes, 100 test episodes, 3 seeds per cell, under the
# paper's protocol (Section 4.1, as paper.yaml): one agent per (p, seed) goes through the mazes
# in turn. The p = 0.5 cell is paper.yaml's DDQNA cell, seeds 0-2 (stacked = alone, so the same
# runs bit for bit).
format: ddqna-experiment/1
name: ablation-p
description: Tables 2 and 3 — DDQNA with A* probability p ∈ {0.25, 0.5, 0.75} on environments 1–8.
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
  - algo: ddqna
    grid:
      p: [0.25, 0.5, 0.75]
seeds: 3
episodes: 2000
test_episodes: 100
tables: [ablation-p]
