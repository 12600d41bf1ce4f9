# expect: 5 outputs.field_resolution belief field cells
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
outputs: {field_resolution: 0.002}
