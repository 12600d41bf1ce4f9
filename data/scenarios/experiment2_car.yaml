# The paper's experiment 2: a 3-DOF car-like robot starts on the left of a central obstacle
# with one hazard source, must not be exposed to g > 10 (alpha), CVaR at beta = 0.2, and
# replans with risk-aware iGPMP2 at every step. The source sits beside the obstacle on the
# side a risk-unaware plan takes.
name: experiment2_car
description: paper experiment 2 (car, central obstacle, one source, alpha 10, CVaR beta 0.2)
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
    - radius: 0.2
      offset: [0.15, 0]
    - radius: 0.2
      offset: [-0.15, 0]
start:
  position: [1, 5.4]
  heading: 0
goal:
  position: [9, 5.4]
  heading: 0
duration: 15
hazard:
  sources:
    - centre: [5, 5.8]
sensor:
  noise_variance: 0.5
  spacing: 0.1
gp:
  signal_variance: 45
  length_scale: 1.0
risk:
  metric: cvar
  beta: 0.2
  alpha: 10
  gamma: 0.3
planner:
  type: igpmp2
outputs:
  animation: true
expect:
  risk_matters: true
