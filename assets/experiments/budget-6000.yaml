# Issue 3 diagnosis: DDQNA on the three paper-style mazes it never solves within the paper's
# 2000 episodes, given 3x the budget (epsilon reaches 0.01 at about episode 2000 either way;
# the extra episodes train at epsilon 0.01 with A* p = 0.5). 3 seeds, 100 test episodes.
format: ddqna-experiment/1
name: budget-6000
description: DDQNA on env-03, env-05 and env-07 with 6000 training episodes (3x the paper's budget).
mazes:
  - saves/mazes/paper/env-03.yaml
  - saves/mazes/paper/env-05.yaml
  - saves/mazes/paper/env-07.yaml
algos:
  - algo: ddqna
seeds: 3
episodes: 6000
test_episodes: 100
