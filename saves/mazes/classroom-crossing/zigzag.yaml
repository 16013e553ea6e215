format: ddqna-maze/1
name: crossing-zigzag
seed: 36
grid:
  - "S...#......."
  - "....#....O.."
  - "....#...#..."
  - "....#...#..."
  - "....#...#..."
  - "....#...#..."
  - "....#...#..."
  - "....#...#..."
  - "..O.....#..."
  - "........#..G"
dynamic_obstacles:
- cell: [1, 9]
  motion: patrol
  waypoints:
  - [1, 6]
  - [1, 10]
- cell: [8, 2]
  motion: patrol
  waypoints:
  - [8, 2]
  - [8, 6]
