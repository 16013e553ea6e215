# Issue 6 equivalence check: the same DDQNA runs as paper.yaml (env-01 ... env-08, 3 seeds,
# 2000 episodes, 100 test episodes) but each trained ALONE (stack: 1, the K = 1 path).
# Compare with the stacked (K = 8) runs of paper.yaml:
#   python -m agents.study.equivalence saves/runs/study-paper saves/runs/study-k1
format: ddqna-experiment/1
name: equivalence-k1
description: DDQNA on environments 1-8 trained one run at a time (K = 1), to compare with the stacked runs.
mazes:
  - saves/mazes/paper/env-01.yaml
  - saves/mazes/paper/env-02.yaml
  - saves/mazes/paper/env-03.yaml
  - saves/mazes/paper/env-04.yaml
  - saves/mazes/paper/env-05.yaml
  - saves/mazes/paper/env-06.yaml
  - saves/mazes/paper/env-07.yaml
  - saves/mazes/paper/env-08.yaml
algos: [ddqna]
seeds: 3
episodes: 2000
test_episodes: 100
stack: 1
tables: [algorithms]
