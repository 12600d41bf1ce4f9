# expect: 7 map.circles[0].radius missing required key
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
map:
  circles:
    - centre: [5, 5]
