# expect: 10 planner.type cautious mode plans with iGPMP2
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
gp: {signal_variance: 400}
risk:
  alpha: 30
  mode: cautious
planner:
  type: bitstar
