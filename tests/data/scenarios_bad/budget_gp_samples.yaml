# expect: 6 sensor.spacing GP samples
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
duration: 1000
sensor: {spacing: 0.0001}
