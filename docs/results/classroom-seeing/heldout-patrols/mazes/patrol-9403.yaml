format: ddqna-maze/1
name: patrol-9403
seed: 9403
grid:
  - ".....##..##."
  - "..#........#"
  - ".#..#.....#."
  - "..#........."
  - "..#........."
  - "....#......."
  - "G....#...#.#"
  - "...OO....#.."
  - "....#......."
  - "...###....S#"
  - "#..........."
  - ".....#..#..."
dynamic_obstacles:
- cell: [7, 3]
  motion: patrol
  waypoints:
  - [7, 3]
  - [10, 3]
- cell: [7, 4]
  motion: patrol
  waypoints:
  - [7, 4]
  - [7, 8]
