# expect: 6 robot.spheres the robot needs at least one sphere
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
robot:
  spheres: []
