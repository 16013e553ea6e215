format: ddqna-maze/1
name: patrol-9410
seed: 9410
grid:
  - ".#.........#"
  - ".#.........."
  - "#..#..#....#"
  - ".#..#..#..##"
  - "#....##....."
  - "........#.#S"
  - ".#.#..#....."
  - "...#...O...."
  - "#...#...##.."
  - "G##..#......"
  - ".....O......"
  - "..#.....###."
dynamic_obstacles:
- cell: [7, 7]
  motion: patrol
  waypoints:
  - [7, 7]
  - [10, 7]
- cell: [10, 5]
  motion: patrol
  waypoints:
  - [10, 5]
  - [9, 7]
