# expect: 5 planner.igpmp2.interpolation_points must be <= 1000
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
planner: {igpmp2: {interpolation_points: 1000000000}}
