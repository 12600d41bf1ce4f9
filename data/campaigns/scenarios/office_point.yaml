# Base scenario of the office_point campaign: a point robot follows the main corridor of a
# map_server office floor (data/maps/office.yaml, 14 m x 10 m, 1.6 m corridors) from its west
# to its east end. A hazard source sits on the cross junction half way, so the short route
# crosses it; the loop by the west, north and east corridors (about 19 m against 11.6 m)
# avoids it. alpha 30, CVaR beta 0.05.
name: office_point
description: point robot, map_server office, a source on the junction of the direct corridor, a longer loop
seed: 5
map:
  map_server: ../../maps/office.yaml
robot:
  type: point
  spheres:
    - radius: 0.2
      offset: [0, 0]
start:
  position: [1.2, 5.0]
goal:
  position: [12.8, 5.0]
duration: 13
hazard:
  sources:
    - centre: [7, 5]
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
