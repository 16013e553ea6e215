format: ddqna-maze/1
name: patrol-9406
seed: 9406
grid:
  - "#......#..#."
  - ".O..#....S.#"
  - "..##........"
  - ".O..###...#."
  - ".......#..#."
  - ".#..#..##..."
  - "......##.###"
  - "......#.#..."
  - "....#..##..."
  - ".#..#...###."
  - ".#......#..."
  - "..G....###.."
dynamic_obstacles:
- cell: [1, 1]
  motion: patrol
  waypoints:
  - [1, 1]
  - [3, 0]
- cell: [3, 1]
  motion: patrol
  waypoints:
  - [3, 1]
  - [6, 2]
