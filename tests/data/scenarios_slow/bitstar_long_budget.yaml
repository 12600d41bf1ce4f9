# warn: 5 planner.bitstar.budget_s no iteration cap
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
planner: {type: bitstar, bitstar: {budget_s: 1e12}}
