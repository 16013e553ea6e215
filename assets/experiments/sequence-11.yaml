# The paper's whole training sequence (Table 5: num_train_environments = 11; Section 4.1): the
# paper's DDQNA through environments 1-8 and then 9-11 (12x12, 15x15, 18x18), each of the last
# three with one dynamic obstacle like environments 1-8 (the paper does not say which of its
# 1-3 obstacle variants stood in the sequence). Environment k is tested with the weights saved
# after it. The first eight stages are the paper study's DDQNA runs (paper.yaml, same seeds and
# settings): copy its runs/env-0?__ddqna__s? folders into this study's runs/ and only the last
# three stages train. 5 seeds, as the paper study's DDQNA cells.
format: ddqna-experiment/1
name: sequence-11
description: The paper's DDQNA through all eleven environments in turn (Section 4.1, Table 5).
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
  - saves/mazes/paper/env-09-k1.yaml
  - saves/mazes/paper/env-10-k1.yaml
  - saves/mazes/paper/env-11-k1.yaml
algos:
  - {algo: ddqna, seeds: 5}
seeds: 5
episodes: 2000
test_episodes: 100
tables: [algorithms]
stack: 8
