# expect: 2 map.map_server maxval 0
map: {map_server: maps/maxval_zero.yaml}
start: {position: [1, 1]}
goal: {position: [3, 3]}
