# Table 13 of the paper: DDQN (standard reward) against DDQN* (the shaped reward of Eq. 1,
# same network, no A*) on environments 1-8; 2000 training episodes, 100 test episodes, 3 seeds.
format: ddqna-experiment/1
name: reward-shaping
description: Table 13 — DDQN against DDQN* (reward shaping alone) on environments 1–8.
mazes:
  - saves/mazes/paper/env-01.yaml
  - saves/mazes/paper/env-02.yaml
  - saves/mazes/paper/env-03.yaml
  - saves/mazes/paper/env-04.yaml
  - saves/mazes/paper/env-05.yaml
  - saves/mazes/paper/env-06.yaml
  - saves/mazes/paper/env-07.yaml
  - saves/mazes/paper/env-08.yaml
algos: [ddqn, ddqn-star]
seeds: 3
episodes: 2000
test_episodes: 100
tables: [reward-shaping]
