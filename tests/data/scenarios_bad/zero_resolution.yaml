# expect: 5 world.resolution must be > 0, got 0
world:
  min: [0, 0]
  max: [10, 10]
  resolution: 0
start: {position: [1, 1]}
goal: {position: [9, 9]}
