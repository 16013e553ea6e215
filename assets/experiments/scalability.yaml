# Tables 11 and 12 of the paper: DDQNA on environments 9 (12x12), 10 (15x15) and 11 (18x18),
# each with 1, 2 and 3 dynamic obstacles; 2000 training episodes, 100 test episodes, 3 seeds.
format: ddqna-experiment/1
name: scalability
description: Tables 11 and 12 — DDQNA on environments 9–11 with 1, 2 and 3 dynamic obstacles.
mazes:
  - saves/mazes/paper/env-09-k1.yaml
  - saves/mazes/paper/env-09-k2.yaml
  - saves/mazes/paper/env-09-k3.yaml
  - saves/mazes/paper/env-10-k1.yaml
  - saves/mazes/paper/env-10-k2.yaml
  - saves/mazes/paper/env-10-k3.yaml
  - saves/mazes/paper/env-11-k1.yaml
  - saves/mazes/paper/env-11-k2.yaml
  - saves/mazes/paper/env-11-k3.yaml
algos: [ddqna]
seeds: 3
episodes: 2000
test_episodes: 100
tables: [scalability]
