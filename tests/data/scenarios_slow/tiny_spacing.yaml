# warn: 5 sensor.spacing GP samples
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
sensor: {spacing: 5e-324}
