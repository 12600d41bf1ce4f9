# expect: 5 - holds one YAML document; a second one starts here
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
---
seed: 3
