# expect: 5 duration expected a number, got a map
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
duration: {seconds: 10}
