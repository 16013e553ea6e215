format: ddqna-maze/1
name: patrol-9501
seed: 9501
grid:
  - ".#.....#.##G"
  - ".##.....##.."
  - "##....#....."
  - ".....###...#"
  - "...#.#......"
  - ".#...#.O.##."
  - ".#.#.OO....."
  - "..#..#.....#"
  - ".....#......"
  - "##S..#.#.##."
  - "...##......#"
  - "#..#.#.#.#.."
dynamic_obstacles:
- cell: [5, 7]
  motion: patrol
  waypoints:
  - [5, 7]
  - [6, 4]
- cell: [6, 5]
  motion: patrol
  waypoints:
  - [6, 5]
  - [7, 4]
- cell: [6, 6]
  motion: patrol
  waypoints:
  - [6, 6]
  - [5, 4]
