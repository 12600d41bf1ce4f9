# expect: 8 hazard.sources[0].gain must be a finite number, got .nan
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
hazard:
  sources:
    - centre: [5, 5]
      gain: .nan
