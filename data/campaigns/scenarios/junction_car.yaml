# Base scenario of the junction_car campaign: a car crosses a map_server cross junction
# (data/maps/junction.yaml, 12 m x 12 m, 1.6 m roads) from the west arm to the east arm. A
# hazard source sits on the junction, so the straight route crosses it; the north or south
# half of the ring road around the junction is the longer loop. alpha 10, CVaR beta 0.2.
name: junction_car
description: car, map_server cross junction inside a ring road, a source on the junction
seed: 5
map:
  map_server: ../../maps/junction.yaml
robot:
  type: car
  spheres:
    - radius: 0.2
      offset: [0.15, 0]
    - radius: 0.2
      offset: [-0.15, 0]
start:
  position: [1.6, 6.0]
  heading: 0
goal:
  position: [10.4, 6.0]
  heading: 0
duration: 13
hazard:
  sources:
    - centre: [6, 6]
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
