# The dropout test's re-run of the paper's DDQNA cell alone (its runs are the same runs as the
# whole study's, bit for bit: a run trains as it would in any stack).
# Tables 6 and 7 of the paper under its training protocol (Section 4.1, Table 5's
# num_train_environments): for every algorithm and seed one agent is trained on environment 1,
# then goes on to environment 2 with its weights, target network, optimizer state and replay
# memory (epsilon reset to 1.0), and so on through environment 8; environment k is tested with
# the weights saved after it. 2000 training episodes and 100 test episodes per environment (paper
# Table 5), blocked moves keep the agent in place (blocked_move: stay, the default). 3 seeds per
# cell, 5 for the DDQNA cells. paper-independent.yaml trains every maze from scratch instead.
format: ddqna-experiment/1
name: paper-ddqna
description: The paper's DDQNA cell of paper.yaml alone (the paper's protocol, one agent through environments 1–8 in turn), 5 seeds, tested greedy and with dropout left on.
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
