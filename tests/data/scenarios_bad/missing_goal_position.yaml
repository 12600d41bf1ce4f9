# expect: 4 goal.position missing required key
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal:
  heading: 0
