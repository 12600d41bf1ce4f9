# expect: 2 world missing required key (the world bounds, unless map.map_server gives them)
start: {position: [1, 1]}
goal: {position: [9, 9]}
map:
  circles:
    - {centre: [5, 5], radius: 1}
