# expect: 9 risk.check cautious mode checks the whole plan
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
gp: {signal_variance: 400}
risk:
  alpha: 30
  mode: cautious
  check: execution
