# The paper's second experiment: a car starting on the left of one central obstacle, one
# hazard source, alpha = 10, CVaR at beta = 0.2, iGPMP2 replanning at every step.
name: car_obstacle
seed: 7
world:
  min: [0, 0]
  max: [10, 10]
map:
  circles:
    - centre: [5, 5]
      radius: 1.5
robot:
  type: car
  spheres:
    - radius: 0.25
      offset: [0.2, 0]
    - radius: 0.25
      offset: [-0.2, 0]
start:
  position: [1, 5]
  heading: 0
goal:
  position: [9, 5]
  heading: 0
duration: 20
hazard:
  sources:
    - centre: [5, 7.5]
risk:
  metric: cvar
  beta: 0.2
  alpha: 10
planner:
  type: igpmp2
expect:
  risk_matters: true
