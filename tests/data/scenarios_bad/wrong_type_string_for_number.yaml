# expect: 6 risk.alpha expected a number, got 'thirty'
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
risk:
  alpha: thirty
