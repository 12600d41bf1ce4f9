# expect: 5 risk.beta must be in (0, 1), got 0
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
risk: {beta: 0}
