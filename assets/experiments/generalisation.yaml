# Issue 8 baseline: the paper-style position-only DDQNA, retrained on each of 16 of the
# unseen 10x10 mazes (the first 16 of random:10x10:density=0.2:dynamic=1:count=100:seed=100000,
# shipped in saves/mazes/unseen-10x10/). The maze-independent agent and the planners are
# measured on all 100 unseen mazes with `test --mazes` (README, "Generalisation"):
#   python main.py train --mazes random:10x10:density=0.2:dynamic=1:count=5000:seed=0 --algo ddqna \
#       --episodes 30000 --seed 0 --out saves/runs/gen-local --set hidden=128
#   python main.py test saves/runs/gen-local --mazes random:10x10:density=0.2:dynamic=1:count=100:seed=100000 --episodes 10
#   python main.py test astar-replan --mazes random:10x10:density=0.2:dynamic=1:count=100:seed=100000 --episodes 10 --out DIR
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
