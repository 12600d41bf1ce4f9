# expect: 7 planner.igpmp2.intervals expected an integer, got '50.5'
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
planner:
  igpmp2:
    intervals: 50.5
