# expect: 2 start missing required key
world: {min: [0, 0], max: [10, 10]}
goal: {position: [9, 9]}
