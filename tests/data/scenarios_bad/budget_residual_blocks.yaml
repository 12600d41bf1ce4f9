# expect: 5 planner.igpmp2.interpolation_points residual blocks per window
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
planner: {igpmp2: {intervals: 900, interpolation_points: 1000}}
