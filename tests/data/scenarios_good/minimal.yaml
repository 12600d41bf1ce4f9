# The smallest valid scenario: world bounds, start and goal. Everything else is a default.
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
