# expect: 6 - one YAML document, found 2
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
---
seed: 3
