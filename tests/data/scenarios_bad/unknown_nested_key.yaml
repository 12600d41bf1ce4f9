# expect: 7 risk.bta did you mean 'beta'?
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
risk:
  alpha: 20
  bta: 0.1
