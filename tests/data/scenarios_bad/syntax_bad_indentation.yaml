# expect: 6 - YAML syntax error: end of map not found
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal:
    position: [9, 9]
  heading: 0
