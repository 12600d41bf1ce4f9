# expect: 5 robot.max_speed mission time
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
robot: {max_speed: 1e-9}
planner: {type: bitstar}
