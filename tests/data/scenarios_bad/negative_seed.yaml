# expect: 2 seed expected an integer in [0, 2^64 - 1], got '-1'
seed: -1
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
