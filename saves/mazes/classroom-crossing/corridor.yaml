format: ddqna-maze/1
name: crossing-corridor
seed: 32
grid:
  - "##########"
  - "##########"
  - "##########"
  - "S...O....G"
  - ".........."
  - "##########"
  - "##########"
  - "##########"
dynamic_obstacles:
- cell: [3, 4]
  motion: patrol
  waypoints:
  - [3, 7]
  - [3, 2]
