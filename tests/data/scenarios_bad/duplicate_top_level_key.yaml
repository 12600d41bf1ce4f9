# expect: 5 goal duplicate key (first written at line 4)
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
goal: {position: [8, 8]}
