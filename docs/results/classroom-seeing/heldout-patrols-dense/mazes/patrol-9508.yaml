format: ddqna-maze/1
name: patrol-9508
seed: 9508
grid:
  - ".#.##..##..."
  - "#..#........"
  - "...#....#..."
  - "....S......."
  - "...##...O#.."
  - ".##..###..#."
  - "..#...#.#O.."
  - "#..#..##..O."
  - "......#.###."
  - "......#.#..."
  - "....###.#..G"
  - "...........#"
dynamic_obstacles:
- cell: [4, 8]
  motion: patrol
  waypoints:
  - [4, 8]
  - [3, 10]
- cell: [6, 9]
  motion: patrol
  waypoints:
  - [6, 9]
  - [5, 8]
- cell: [7, 10]
  motion: patrol
  waypoints:
  - [7, 10]
  - [8, 11]
