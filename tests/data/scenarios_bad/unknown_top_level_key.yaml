# expect: 5 risks did you mean 'risk'?
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
risks:
  beta: 0.1
