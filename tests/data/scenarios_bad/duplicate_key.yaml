# expect: 7 risk.beta duplicate key (first written at line 6)
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
risk:
  beta: 0.05
  beta: 0.2
