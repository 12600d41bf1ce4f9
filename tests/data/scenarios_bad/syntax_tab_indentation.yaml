# expect: 5 - a tab character in the indentation
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal:
	position: [9, 9]
