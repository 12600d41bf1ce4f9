# expect: 4 world.max must exceed world.min (0, 0) in x and y, got (10, -1)
world:
  min: [0, 0]
  max: [10, -1]
start: {position: [1, 1]}
goal: {position: [9, 9]}
