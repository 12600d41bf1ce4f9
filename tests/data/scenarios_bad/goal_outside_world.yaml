# expect: 4 goal is outside the world bounds [0, 10] x [0, 10]
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [12, 9]}
