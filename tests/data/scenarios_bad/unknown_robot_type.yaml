# expect: 6 robot.type unknown robot type 'tank'
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
robot:
  type: tank
