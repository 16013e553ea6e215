format: ddqna-maze/1
name: patrol-9404
seed: 9404
grid:
  - "...#..#....#"
  - "........#..#"
  - "##..#..##..#"
  - "....S......."
  - ".#.......#.#"
  - ".....#.#...."
  - "#...#...#..."
  - ".#.#.#.O.##."
  - "#.......O..."
  - ".....#..#..#"
  - ".......#...."
  - ".......#.G.#"
dynamic_obstacles:
- cell: [7, 7]
  motion: patrol
  waypoints:
  - [7, 7]
  - [11, 5]
- cell: [8, 8]
  motion: patrol
  waypoints:
  - [8, 8]
  - [9, 3]
