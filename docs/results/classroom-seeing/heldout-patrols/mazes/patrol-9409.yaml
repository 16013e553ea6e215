format: ddqna-maze/1
name: patrol-9409
seed: 9409
grid:
  - "###..#.....#"
  - "...#...#...."
  - ".#..#..#.#.."
  - "..#..##....."
  - ".##S......##"
  - "#........#.."
  - "....##...##."
  - "........#.##"
  - "..#.O..#...."
  - "......O....."
  - "###..#..#.#."
  - "......#...G#"
dynamic_obstacles:
- cell: [8, 4]
  motion: patrol
  waypoints:
  - [8, 4]
  - [7, 0]
- cell: [9, 6]
  motion: patrol
  waypoints:
  - [9, 6]
  - [5, 7]
