format: ddqna-maze/1
name: patrol-9510
seed: 9510
grid:
  - ".......#...."
  - "#.#.#...#..."
  - "........##.."
  - "#.##...##..#"
  - ".........##G"
  - "..###..#..#."
  - ".#..#..#...."
  - "#..#...#..##"
  - "S#.##.#.#..."
  - ".....O.#..#."
  - "....#.OO...."
  - ".####.##...."
dynamic_obstacles:
- cell: [9, 5]
  motion: patrol
  waypoints:
  - [9, 5]
  - [11, 5]
- cell: [10, 6]
  motion: patrol
  waypoints:
  - [10, 6]
  - [10, 8]
- cell: [10, 7]
  motion: patrol
  waypoints:
  - [10, 7]
  - [9, 6]
