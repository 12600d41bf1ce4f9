# expect: 2 world.resolution 1e-05 m gives a 1e+06 x 1e+06 grid
world: {min: [0, 0], max: [10, 10], resolution: 0.00001}
start: {position: [1, 1]}
goal: {position: [9, 9]}
