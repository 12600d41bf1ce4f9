# expect: 8 risk.mode cautious mode needs the prior risk of unexplored space above alpha
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
gp: {signal_variance: 196}
risk:
  alpha: 30
  mode: cautious
