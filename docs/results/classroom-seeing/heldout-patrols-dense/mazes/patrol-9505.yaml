format: ddqna-maze/1
name: patrol-9505
seed: 9505
grid:
  - "#.##.......#"
  - ".##...#...G."
  - ".#.#O.O..#.."
  - "##.#.##...##"
  - "...#O#.#...."
  - ".##........#"
  - ".......#..#."
  - "....#.....#."
  - "..S#....##.."
  - "....#.#...##"
  - "..#.#....#.."
  - ".#..#..#..##"
dynamic_obstacles:
- cell: [2, 4]
  motion: patrol
  waypoints:
  - [2, 4]
  - [6, 4]
- cell: [2, 6]
  motion: patrol
  waypoints:
  - [2, 6]
  - [3, 4]
- cell: [4, 4]
  motion: patrol
  waypoints:
  - [4, 4]
  - [6, 4]
