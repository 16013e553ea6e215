format: ddqna-maze/1
name: patrol-9405
seed: 9405
grid:
  - ".##G.......#"
  - "##........#."
  - ".....##.#..."
  - "...#........"
  - "#...#.O...#."
  - "...#.#.O#..."
  - ".....##...#."
  - "...#.#...##."
  - ".#..#..#...#"
  - "#..##.S..#.."
  - "...#..#....#"
  - ".#.......#.#"
dynamic_obstacles:
- cell: [4, 6]
  motion: patrol
  waypoints:
  - [4, 6]
  - [7, 6]
- cell: [5, 7]
  motion: patrol
  waypoints:
  - [5, 7]
  - [8, 5]
