# expect: 7 gp.noise_variance defaults to sensor.noise_variance = 0
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
sensor:
  noise_variance: 0
gp:
  length_scale: 2
