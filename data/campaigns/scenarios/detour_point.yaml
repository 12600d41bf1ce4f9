# Base scenario of the detour_point campaign: a point robot crosses an open 12 m x 10 m
# field between two central obstacles; a hazard source sits on the straight start-goal line,
# in the gap. The circle above the line narrows the upper detour (between the hazard and the
# circle); the lower detour, above the rectangle, is wider. alpha 30, CVaR beta 0.05.
name: detour_point
description: point robot, a source on the straight line between two obstacles, the upper detour narrowed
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
  type: point
  spheres:
    - radius: 0.2
      offset: [0, 0]
start:
  position: [1.3, 4.8]
goal:
  position: [10.7, 4.8]
duration: 12
hazard:
  sources:
    - centre: [6, 4.8]
      orbit_radius: 0
sensor:
  noise_variance: 0.5
  spacing: 0.1
gp:
  signal_variance: 196
  length_scale: 1.0
risk:
  metric: cvar
  beta: 0.05
  alpha: 30
  gamma: 0.1
planner:
  type: igpmp2
outputs:
  animation: true
expect:
  risk_matters: true
