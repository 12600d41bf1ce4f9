# expect: 5 duration must be > 0, got -3
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
duration: -3
