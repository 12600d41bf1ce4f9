# expect: 16 planner.type BIT* plans for the point robot only
world: {min: [0, 0], max: [10, 10]}
robot:
  type: car
  spheres:
    - radius: 0.2
      offset: [0, 0]
start:
  position: [1, 5]
  heading: 0
goal:
  position: [9, 5]
  heading: 0
duration: 15
planner:
  type: bitstar
