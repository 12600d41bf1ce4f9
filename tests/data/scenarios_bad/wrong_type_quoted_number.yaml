# expect: 6 risk.gamma expected a number, got the string '0.1'
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
risk:
  gamma: "0.1"
