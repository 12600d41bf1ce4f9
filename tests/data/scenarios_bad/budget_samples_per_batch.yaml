# expect: 5 planner.bitstar.samples_per_batch must be <= 100000
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
planner: {type: bitstar, bitstar: {samples_per_batch: 1000000000, max_iterations: 10}}
