# Base scenario of the detour_car campaign: a car crosses an open 12 m x 10 m field between
# two central obstacles; a hazard source sits on the straight start-goal line, in the gap.
# The circle above the line narrows the upper detour (between the hazard and the circle);
# the lower detour, above the rectangle, is wider. alpha 10, CVaR beta 0.2 (experiment 2).
name: detour_car
description: car, a source on the straight line between two obstacles, the upper detour narrowed
seed: 5
world:
  min: [0, 0]
  max: [12, 10]
map:
  circles:
    - centre: [6, 7.3]
      radius: 1.1
  rectangles:
    - centre: [6, 1.6]
      size: [2.4, 1.6]
robot:
  type: car
  spheres:
    - radius: 0.2
      offset: [0.15, 0]
    - radius: 0.2
      offset: [-0.15, 0]
start:
  position: [1.3, 4.8]
  heading: 0
goal:
  position: [10.7, 4.8]
  heading: 0
duration: 14
hazard:
  sources:
    - centre: [6, 4.8]
      orbit_radius: 0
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
