# expect: 7 - YAML syntax error: end of sequence flow not found
# yaml-cpp notices the [ left open on line 6 only on line 7, and reports line 7.
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal:
  position: [9, 9
duration: 10
