# Smoke study: two mazes, two algorithms (one stacked DQN batch, SB3 runs one by one), two
# seeds, tiny budgets. Checks the whole pipeline — runs, resume, statistics, report, plots —
# in well under two minutes on a 2-core machine. Its numbers mean nothing.
format: ddqna-experiment/1
name: smoke
description: Pipeline check — env-01 and env-02, DDQNA and PPO, 2 seeds, 20 episodes.
mazes:
  - saves/mazes/paper/env-01.yaml
  - saves/mazes/paper/env-02.yaml
algos: [ddqna, ppo]
seeds: 2
episodes: 20
test_episodes: 10
settings:
  max_steps: 200
tables: [algorithms]
