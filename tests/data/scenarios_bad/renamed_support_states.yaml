# expect: 7 planner.igpmp2.support_states renamed to 'intervals'
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
planner:
  igpmp2:
    support_states: 40
