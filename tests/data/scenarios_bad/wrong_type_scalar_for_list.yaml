# expect: 6 map.circles expected a list, got '3'
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
map:
  circles: 3
