format: ddqna-maze/1
name: val-loop
seed: 43
grid:
  - ".........."
  - ".########."
  - ".########."
  - ".########."
  - "S########G"
  - ".########."
  - "....O....."
dynamic_obstacles:
- cell: [6, 4]
  motion: patrol
  waypoints:
  - [6, 1]
  - [6, 8]
