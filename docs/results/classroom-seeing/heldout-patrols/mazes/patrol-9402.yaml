format: ddqna-maze/1
name: patrol-9402
seed: 9402
grid:
  - "#...##...###"
  - "....#...#..#"
  - "#...#......#"
  - "G....O.O..#."
  - "..#.#......."
  - ".#.....#..S."
  - "..#..#......"
  - "..#........."
  - "....#......."
  - "..........#."
  - ".#.....#.#.."
  - ".....#......"
dynamic_obstacles:
- cell: [3, 5]
  motion: patrol
  waypoints:
  - [3, 5]
  - [5, 4]
- cell: [3, 7]
  motion: patrol
  waypoints:
  - [3, 7]
  - [7, 9]
