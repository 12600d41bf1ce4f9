# expect: 5 planner.type must be one of igpmp2, bitstar, hybrid, got 'rrt'
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
planner: {type: rrt}
