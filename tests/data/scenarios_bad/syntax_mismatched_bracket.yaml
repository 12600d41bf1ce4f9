# expect: 3 - YAML syntax error: illegal flow end
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1}
goal: {position: [9, 9]}
