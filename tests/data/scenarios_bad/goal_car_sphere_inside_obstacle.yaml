# expect: 12 goal overlaps an obstacle
world: {min: [0, 0], max: [10, 10]}
map:
  circles:
    - {centre: [9.5, 5], radius: 0.3}
robot:
  type: car
  spheres:
    - {radius: 0.2, offset: [0, 0]}
    - {radius: 0.2, offset: [0.8, 0]}
start: {position: [1, 5], heading: 0}
goal: {position: [8.5, 5], heading: 0}
