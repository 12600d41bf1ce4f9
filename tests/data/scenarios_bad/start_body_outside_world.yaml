# expect: 3 start reaches outside the world bounds
world: {min: [0, 0], max: [10, 10]}
start: {position: [0.1, 5]}
goal: {position: [9, 9]}
