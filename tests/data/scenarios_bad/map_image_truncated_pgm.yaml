# expect: 2 map.map_server truncated PGM/PPM
map: {map_server: maps/truncated.yaml}
start: {position: [1, 1]}
goal: {position: [3, 3]}
