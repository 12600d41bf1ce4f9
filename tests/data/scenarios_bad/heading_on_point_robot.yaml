# expect: 3 start.heading only a car has a heading (robot.type is point)
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1], heading: 0.5}
goal: {position: [9, 9]}
