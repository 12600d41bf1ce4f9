# expect: 2 map.map_server duplicate key
map: {map_server: maps/duplicate_key.yaml}
start: {position: [1, 1]}
goal: {position: [3, 3]}
