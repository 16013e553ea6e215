# Baseline for the seeing agent (README, "Generalisation"): the paper-style position-only DDQNA,
# retrained on each of 16 of the unseen 10x10 mazes (the first 16 of
# random:10x10:density=0.2:dynamic=1:count=100:seed=100000, shipped in saves/mazes/unseen-10x10/).
# The maze-independent seeing agent and the planners are measured on all 100 unseen mazes:
#   make seeing-agent        # train --mazes random:10x10:density=0.2:dynamic=1:count=5000:seed=0 --preset seeing --seed 0
#   sh docs/results/scripts/seeing-agent/measure.sh saves/runs/seeing-agent      # the agent and the planners
#   sh docs/results/scripts/seeing-agent/table.sh
# Measured under blocked_move: stay (3 seeds of the seeing preset): 93.0 % goal on the 100 unseen
# 10x10 mazes, path ratio 2.11; astar-replan 95.9 % / 1.23; astar-static 77.0 % / 1.01.
# This study under stay: 59.8 % goal (seeds 61.9 / 73.1 / 44.4), path ratio 1.08
# (docs/results/generalisation/); under collide (an earlier session) it reached 28.5 % / 1.05.
format: ddqna-experiment/1
name: generalisation
description: Position-only DDQNA retrained per maze on 16 unseen 10x10 mazes (issue 8 baseline).
mazes:
  - saves/mazes/unseen-10x10/*.yaml
algos: [ddqna]
seeds: 3
episodes: 2000
test_episodes: 10
tables: [algorithms]
