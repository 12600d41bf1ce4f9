# expect: 2 - not valid UTF-8
name: café
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
