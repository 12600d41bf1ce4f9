# expect: 6 start overlaps an obstacle
world: {min: [0, 0], max: [10, 10]}
map:
  rectangles:
    - {centre: [3, 1], size: [2, 2]}
start: {position: [1.85, 1]}
goal: {position: [9, 9]}
