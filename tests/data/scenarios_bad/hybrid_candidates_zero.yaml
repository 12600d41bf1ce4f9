# expect: 7 planner.hybrid.candidates must be >= 1, got 0
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
planner:
  type: hybrid
  hybrid: {candidates: 0}
