# expect: 5 goal.position[1] expected a number, got 'nine'
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal:
  position: [9, nine]
