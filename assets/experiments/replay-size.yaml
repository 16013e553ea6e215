# Issue 3 diagnosis: does the replay buffer size (ours to choose; default 50 000) change what
# DDQNA learns in the paper's budget? Environments 1-8, 2000 episodes, 3 seeds.
format: ddqna-experiment/1
name: replay-size
description: DDQNA with replay buffers of 2000, 5000, 10 000 and 20 000 transitions on environments 1–8.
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
      replay_size: [2000, 5000, 10000, 20000]
seeds: 3
episodes: 2000
test_episodes: 100
