format: ddqna-maze/1
name: patrol-9504
seed: 9504
grid:
  - "...####..#.."
  - "#G...#.#...."
  - "###O.......#"
  - ".#.........#"
  - ".#....##...."
  - ".#..#O.#..#."
  - "#...#.O.##.."
  - "....#......#"
  - "..##..#....#"
  - "..###..S.##."
  - "..#....#..#."
  - "#...###..##."
dynamic_obstacles:
- cell: [2, 3]
  motion: patrol
  waypoints:
  - [2, 3]
  - [3, 2]
- cell: [5, 5]
  motion: patrol
  waypoints:
  - [5, 5]
  - [3, 7]
- cell: [6, 6]
  motion: patrol
  waypoints:
  - [6, 6]
  - [8, 5]
