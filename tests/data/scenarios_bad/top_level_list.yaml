# expect: 2 - expected a map with keys name, description, seed
- world: {min: [0, 0], max: [10, 10]}
- start: {position: [1, 1]}
