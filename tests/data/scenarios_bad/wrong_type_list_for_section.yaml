# expect: 3 start expected a map with keys position, heading, got a list of 2 items
world: {min: [0, 0], max: [10, 10]}
start: [1, 1]
goal: {position: [9, 9]}
