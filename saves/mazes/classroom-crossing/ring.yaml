format: ddqna-maze/1
name: crossing-ring
seed: 35
grid:
  - "....O....."
  - ".........."
  - "..######.."
  - "..######.."
  - "..######.G"
  - "S.######.."
  - "..######.."
  - "..######.."
  - "....O....."
  - ".........."
dynamic_obstacles:
- cell: [0, 4]
  motion: patrol
  waypoints:
  - [0, 1]
  - [1, 8]
