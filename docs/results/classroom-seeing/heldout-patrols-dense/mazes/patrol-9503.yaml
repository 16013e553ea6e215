format: ddqna-maze/1
name: patrol-9503
seed: 9503
grid:
  - "#G..#......."
  - ".##.#.....#."
  - "..#.#......."
  - "#.#.OO.....#"
  - "......O#...#"
  - "...#.#...S#."
  - "....#.##...."
  - "............"
  - "......#....."
  - "#...#......."
  - "#...##.##.#."
  - ".##...#....."
dynamic_obstacles:
- cell: [3, 4]
  motion: patrol
  waypoints:
  - [3, 4]
  - [5, 4]
- cell: [3, 5]
  motion: patrol
  waypoints:
  - [3, 5]
  - [3, 8]
- cell: [4, 6]
  motion: patrol
  waypoints:
  - [4, 6]
  - [3, 7]
