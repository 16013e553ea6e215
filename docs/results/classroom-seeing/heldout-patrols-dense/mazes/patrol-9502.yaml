format: ddqna-maze/1
name: patrol-9502
seed: 9502
grid:
  - "..G.......#."
  - ".##.#.O....."
  - "#......O.##."
  - "..###...O###"
  - ".#.....#...."
  - "#..#........"
  - "#...#...#..#"
  - "#.#...#....."
  - "...#...#.S#."
  - ".#..#..#...#"
  - "#.#.#...#..."
  - ".#......##.#"
dynamic_obstacles:
- cell: [1, 6]
  motion: patrol
  waypoints:
  - [1, 6]
  - [4, 5]
- cell: [2, 7]
  motion: patrol
  waypoints:
  - [2, 7]
  - [2, 3]
- cell: [3, 8]
  motion: patrol
  waypoints:
  - [3, 8]
  - [5, 8]
