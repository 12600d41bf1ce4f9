# expect: 5 planner.bitstar.edge_resolution risk samples
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
planner: {type: bitstar, bitstar: {edge_resolution: 1e-300}}
