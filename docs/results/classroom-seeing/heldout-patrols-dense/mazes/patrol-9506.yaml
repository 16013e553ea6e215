format: ddqna-maze/1
name: patrol-9506
seed: 9506
grid:
  - "#O.O...#..#."
  - "..##.O..#..."
  - ".###.##....#"
  - "....#...##.#"
  - ".#...##..#.."
  - ".....#....#."
  - "...###.#.#.."
  - "..#.#.#.#.#."
  - "....#....#S."
  - ".#.#.#..#..."
  - "..#....#...."
  - "#G..#..#...."
dynamic_obstacles:
- cell: [0, 1]
  motion: patrol
  waypoints:
  - [0, 1]
  - [2, 0]
- cell: [0, 3]
  motion: patrol
  waypoints:
  - [0, 3]
  - [2, 4]
- cell: [1, 5]
  motion: patrol
  waypoints:
  - [1, 5]
  - [1, 7]
