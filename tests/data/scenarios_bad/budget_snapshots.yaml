# expect: 5 outputs.snapshots at most 1000 snapshots
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
outputs: {snapshots: 2000000000}
