# expect: 8 planner.hybrid.switch_ratio must be in (0, 1], got 1.5
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
planner:
  type: hybrid
  hybrid:
    switch_ratio: 1.5
