# expect: 6 risk.enabled expected true or false, got 'maybe'
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
risk:
  enabled: maybe
