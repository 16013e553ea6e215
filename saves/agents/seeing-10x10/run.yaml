format: ddqna-run/1
algo: ddqna
seed: 0
config:
  algo: ddqna
  reward: shaped
  guidance_p: 0.5
  guidance_decay: 1.0
  obs: local
  episodes: 12000
  max_steps: 1000
  blocked_move: stay
  epsilon_start: 1.0
  epsilon_end: 0.01
  epsilon_decay: 0.9977
  gamma: 0.99
  target_update_every: 10
  hidden: 128
  dropout: 0.1
  learning_rate: 0.003
  batch_size: 32
  replay_size: 50000
  learning_starts: 64
  local_view: 9
  progress_reward: true
  obstacle_penalty: -20.0
  action_mask: true
  carry_target: true
  carry_optimizer: true
  carry_replay: true
maze:
  format: ddqna-maze/1
  name: random-10x10-s0
  seed: 0
  grid:
  - ..##......
  - .#.#.#....
  - '##...S....'
  - ..#.....O.
  - '........#.'
  - '...#.#...#'
  - .##...#..#
  - '..........'
  - '........#.'
  - G.#...#...
fingerprint: 6fc7c9314507d7ddc947a99b487eb98968719b5e8b44f3922cde71dcc00491a7
versions:
  python: 3.11.7
  torch: 2.13.0+cpu
  numpy: 2.4.6
  gymnasium: 1.4.0
  stable_baselines3: 2.9.2
created: '2026-12-18T12:02:03'
family: random:10x10:density=0.2:dynamic=1:count=5000:seed=0
testing:
  test_episodes: 0
  eval_every: 50
  eval_episodes: 10
