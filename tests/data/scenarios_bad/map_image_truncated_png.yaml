# expect: 2 map.map_server truncated PNG
map: {map_server: maps/short_png.yaml}
start: {position: [1, 1]}
goal: {position: [3, 3]}
