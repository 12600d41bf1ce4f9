# expect: 3 start expected a map with keys position, heading, got an empty value
world: {min: [0, 0], max: [10, 10]}
start:
goal: {position: [9, 9]}
