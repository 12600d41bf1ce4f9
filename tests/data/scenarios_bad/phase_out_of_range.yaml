# expect: 8 hazard.sources[0].phase must be in [0, 1], got 1.5
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
hazard:
  sources:
    - centre: [5, 5]
      phase: 1.5
