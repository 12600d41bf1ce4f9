# expect: 2 map.map_server is a character device
map: {map_server: /dev/null}
start: {position: [1, 1]}
goal: {position: [3, 3]}
