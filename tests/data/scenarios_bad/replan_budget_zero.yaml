# expect: 6 planner.igpmp2.replan_budget_s must be > 0, got 0
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
planner:
  igpmp2: {replan_budget_s: 0}
