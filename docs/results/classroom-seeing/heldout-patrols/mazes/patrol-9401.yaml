format: ddqna-maze/1
name: patrol-9401
seed: 9401
grid:
  - "...........#"
  - "...........G"
  - "..#....O###."
  - ".#.#.#.....#"
  - "..#...O....."
  - ".....#......"
  - "...##.##.#.."
  - "#.....##...."
  - "..S......#.."
  - "#..#....#..."
  - "..##...#...."
  - ".......##.#."
dynamic_obstacles:
- cell: [2, 7]
  motion: patrol
  waypoints:
  - [2, 7]
  - [1, 2]
- cell: [4, 6]
  motion: patrol
  waypoints:
  - [4, 6]
  - [5, 11]
