# warn: 5 risk.beta far in the tail
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
risk: {beta: 1e-308}
