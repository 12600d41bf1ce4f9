# expect: 5 duration exceeds the run budget
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
duration: 1e12
