# expect: 7 planner.hybrid.period_s unknown key
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
planner:
  type: hybrid
  hybrid: {period_s: 3}
