# expect: 5 planner.igpmp2.intervals stored plan samples
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
planner: {igpmp2: {intervals: 100000}}
