# Issue 8 baseline: the paper-style position-only DDQNA, retrained on each of 16 of the
# unseen 10x10 mazes (the first 16 of random:10x10:density=0.2:dynamic=1:count=100:seed=100000,
# shipped in saves/mazes/unseen-10x10/). The maze-independent agent and the planners are
# measured on all 100 unseen mazes with `test --mazes` (README, "Generalisation"):
#   python main.py train --mazes random:10x10:density=0.2:dynamic=1:count=5000:seed=0 --algo ddqna --obs local \
#       --episodes 30000 --seed 0 --out saves/runs/gen-local --set hidden=128 --set local_view=9 \
#       --set shield=true --set progress_reward=true --set guidance_decay=0.999885
#   python main.py test saves/runs/gen-local --mazes random:10x10:density=0.2:dynamic=1:count=100:seed=100000 --episodes 10
#   python main.py test astar-replan --mazes random:10x10:density=0.2:dynamic=1:count=100:seed=100000 --episodes 10 --out DIR
#   python main.py test dstar-lite --mazes random:10x10:density=0.2:dynamic=1:count=100:seed=100000 --episodes 10 --out DIR
#   python main.py test astar-static --mazes random:10x10:density=0.2:dynamic=1:count=100:seed=100000 --episodes 10 --out DIR
# Measured (1000 episodes): local DDQNA 91.0 % goal (seeds 0-2: 90.4, 92.9, 89.7), path ratio 1.37;
# astar-replan 95.9 % / 1.23;
# dstar-lite 95.6 % / 1.23; astar-static 73.8 % / 1.00; this study (position-only) 28.5 % / 1.05.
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
