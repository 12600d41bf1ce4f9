# expect: 8 robot.spheres[0].radius must be > 0, got -0.2
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
robot:
  type: point
  spheres:
    - radius: -0.2
