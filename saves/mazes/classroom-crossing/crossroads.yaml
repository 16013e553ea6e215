format: ddqna-maze/1
name: crossing-crossroads
seed: 34
grid:
  - "####.O.####"
  - "####...####"
  - "####...####"
  - "####...####"
  - "..........."
  - "S.........G"
  - "..........."
  - "####...####"
  - "####...####"
  - "####...####"
  - "####...####"
dynamic_obstacles:
- cell: [0, 5]
  motion: patrol
  waypoints:
  - [0, 5]
  - [10, 5]
