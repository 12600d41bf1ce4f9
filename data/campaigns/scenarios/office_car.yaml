# Base scenario of the office_car campaign: a car drives the main corridor of a map_server
# office floor (data/maps/office.yaml, 14 m x 10 m, 1.6 m corridors) from its west to its east
# end. A hazard source sits on the cross junction half way, so the short route crosses it;
# the loop by the west, north and east corridors (about 19 m against 11.6 m) avoids it.
# alpha 10, CVaR beta 0.2 (experiment 2).
name: office_car
description: car, map_server office, a source on the junction of the direct corridor, a longer loop
seed: 5
map:
  map_server: ../../maps/office.yaml
robot:
  type: car
  spheres:
    - radius: 0.2
      offset: [0.15, 0]
    - radius: 0.2
      offset: [-0.15, 0]
start:
  position: [1.4, 5.0]
  heading: 0
goal:
  position: [12.6, 5.0]
  heading: 0
duration: 16
hazard:
  sources:
    - centre: [7, 5]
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
