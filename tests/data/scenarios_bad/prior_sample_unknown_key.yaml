# expect: 6 hazard.prior_sample.sead
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
hazard:
  prior_sample: {sead: 3}
