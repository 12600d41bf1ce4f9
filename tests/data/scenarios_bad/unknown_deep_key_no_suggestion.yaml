# expect: 8 planner.igpmp2.tolerance allowed keys: intervals, qc
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
planner:
  igpmp2:
    intervals: 40
    tolerance: 1e-6
