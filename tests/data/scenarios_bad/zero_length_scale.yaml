# expect: 7 gp.length_scale must be > 0, got 0
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
gp:
  signal_variance: 100
  length_scale: 0
