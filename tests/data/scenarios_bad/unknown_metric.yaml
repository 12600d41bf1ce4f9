# expect: 6 risk.metric unknown risk metric 'mean'
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
risk:
  metric: mean
