# expect: 6 start overlaps an obstacle
world: {min: [0, 0], max: [10, 10]}
map:
  circles:
    - {centre: [2, 2], radius: 1.5}
start:
  position: [2.5, 2.5]
goal: {position: [9, 9]}
