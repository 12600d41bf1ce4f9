# expect: 7 map.polygons[0].vertices a polygon needs at least 3 vertices, got 2
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
map:
  polygons:
    - vertices: [[4, 4], [6, 6]]
