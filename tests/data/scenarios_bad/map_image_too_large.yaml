# expect: 2 map.map_server pixels; at most 20000 per side
map: {map_server: maps/huge_header.yaml}
start: {position: [1, 1]}
goal: {position: [3, 3]}
