# expect: 5 map.map_server cannot load the map
start: {position: [1, 1]}
goal: {position: [9, 9]}
map:
  map_server: maps/no_image.yaml
