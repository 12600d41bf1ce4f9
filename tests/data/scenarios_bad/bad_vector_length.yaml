# expect: 3 start.position expected [x, y] (a list of 2 numbers), got a list of 3 items
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1, 0]}
goal: {position: [9, 9]}
