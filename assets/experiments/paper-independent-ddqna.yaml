# The dropout test's re-run of the paper's DDQNA cell alone (its runs are the same runs as the
# whole study's, bit for bit: a run trains as it would in any stack).
# Tables 6 and 7 of the paper with every (maze, seed) trained from scratch: A2C, PPO, DDQN,
# DDQN* and DDQNA on environments 1-8, 2000 training episodes and 100 test episodes per run
# (paper Table 5), blocked moves keep the agent in place (blocked_move: stay, the default).
# The paper's own protocol, one agent through the mazes in turn, is paper.yaml; this is the
# comparison that shows what the protocol does. 3 seeds per cell, 5 for the DDQNA cells (their
# per-seed spread is 0-100 %).
format: ddqna-experiment/1
name: paper-independent-ddqna
description: The paper's DDQNA cell of paper-independent.yaml alone (every maze from scratch), 5 seeds, tested greedy and with dropout left on.
protocol: independent
mazes:
  - saves/mazes/paper/env-01.yaml
  - saves/mazes/paper/env-02.yaml
  - saves/mazes/paper/env-03.yaml
  - saves/mazes/paper/env-04.yaml
  - saves/mazes/paper/env-05.yaml
  - saves/mazes/paper/env-06.yaml
  - saves/mazes/paper/env-07.yaml
  - saves/mazes/paper/env-08.yaml
# the last two entries are beyond the paper: DDQNA with action_mask (argmax Q over the allowed
# moves only) and DDQNA with the onehot observation (docs/results/blocked-move-diagnosis.md)
algos:
  - {algo: ddqna, seeds: 5}
seeds: 3
episodes: 2000
test_episodes: 100
# beside the greedy test (the primary figure): every DQN-family run is also tested with its
# training dropout left on, as code that never calls model.eval() tests it (docs/results/dropout-test/)
test_modes: [dropout]
tables: [algorithms, reward-shaping]
# 8 runs share one stacked update (a run trains bit for bit as alone). A core does about as
# many run-steps per second at K = 8 as at K = 24, and stacks of 8 give the two workers enough
# jobs to keep both cores busy to the end (docs/results/paper-cost.md)
stack: 8
