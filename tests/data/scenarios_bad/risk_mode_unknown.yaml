# expect: 7 risk.mode
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
risk:
  alpha: 30
  mode: careful
