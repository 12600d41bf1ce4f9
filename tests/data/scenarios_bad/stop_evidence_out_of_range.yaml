# expect: 5 risk.stop_evidence must be in [0, 1]
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
risk: {stop_evidence: -0.5}
