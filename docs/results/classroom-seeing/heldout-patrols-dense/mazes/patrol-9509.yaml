format: ddqna-maze/1
name: patrol-9509
seed: 9509
grid:
  - "...#.##.#.#."
  - "............"
  - ".....#.#..##"
  - ".###.###..#."
  - "#.#......#.."
  - "#..S#...#.#."
  - "..#...###..#"
  - "..#..#.#...#"
  - "..##.OO#.#.."
  - ".....#.O...."
  - ".......##..."
  - "..#........G"
dynamic_obstacles:
- cell: [8, 5]
  motion: patrol
  waypoints:
  - [8, 5]
  - [7, 6]
- cell: [8, 6]
  motion: patrol
  waypoints:
  - [8, 6]
  - [10, 5]
- cell: [9, 7]
  motion: patrol
  waypoints:
  - [9, 7]
  - [8, 10]
