# expect: 6 map.map_server map file not found
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
map:
  map_server: maps/does_not_exist.yaml
