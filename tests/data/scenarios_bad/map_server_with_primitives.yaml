# expect: 7 map.circles cannot be combined with map.map_server
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
map:
  map_server: maps/no_image.yaml
  circles:
    - {centre: [5, 5], radius: 1}
