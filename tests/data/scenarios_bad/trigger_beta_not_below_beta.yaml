# expect: 10 planner.bitstar.trigger_beta must be in (0, risk.beta = 0.05), got 0.05
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
risk:
  beta: 0.05
planner:
  type: bitstar
  bitstar:
    trigger_beta: 0.05
