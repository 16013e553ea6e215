format: ddqna-maze/1
name: patrol-9407
seed: 9407
grid:
  - ".S##...#...."
  - "#.......#..."
  - "..##........"
  - "............"
  - ".#.##..#...."
  - ".#.#..#....."
  - "O...#..##..."
  - ".O...#....#."
  - "........#..."
  - "...#..#....."
  - "..#.#.#....."
  - "..G....#...."
dynamic_obstacles:
- cell: [6, 0]
  motion: patrol
  waypoints:
  - [6, 0]
  - [9, 2]
- cell: [7, 1]
  motion: patrol
  waypoints:
  - [7, 1]
  - [9, 4]
