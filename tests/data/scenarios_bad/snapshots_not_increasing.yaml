# expect: 6 outputs.snapshots[2] snapshot steps must be increasing, got 4 after 9
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
outputs:
  snapshots: [0, 9, 4]
