format: ddqna-maze/1
name: patrol-9507
seed: 9507
grid:
  - "..#........."
  - "..#.#.##..S."
  - "#.#.....#..."
  - ".#..##......"
  - ".#..#....###"
  - "#..##..#OO#."
  - ".####...#..#"
  - "....#......#"
  - "#.......#O.."
  - ".......#...."
  - "....#.#G#..."
  - "##...#......"
dynamic_obstacles:
- cell: [5, 8]
  motion: patrol
  waypoints:
  - [5, 8]
  - [4, 5]
- cell: [5, 9]
  motion: patrol
  waypoints:
  - [5, 9]
  - [4, 7]
- cell: [8, 9]
  motion: patrol
  waypoints:
  - [8, 9]
  - [6, 9]
