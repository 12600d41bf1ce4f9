# expect: 8 map.circles[1].radius must be > 0, got -0.5
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
map:
  circles:
    - {centre: [5, 5], radius: 1}
    - {centre: [3, 7], radius: -0.5}
