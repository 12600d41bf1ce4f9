# expect: 7 risk.beta must be in (0, 1), got 1.5
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
risk:
  metric: cvar
  beta: 1.5
