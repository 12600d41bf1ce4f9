# A point robot crosses a wall with two gaps (a ROS map_server map). A hazard source sits
# just beyond the gap a risk-unaware plan takes: risk-aware iGPMP2 learns it on approach and
# keeps to the far side of the passage.
name: corridor
description: point robot, map_server corridor map, a source at the exit of a gap
seed: 3
map:
  map_server: ../maps/corridor.yaml
robot:
  type: point
  spheres:
    - radius: 0.2
      offset: [0, 0]
start:
  position: [1, 1]
goal:
  position: [9, 9]
duration: 14
hazard:
  sources:
    - centre: [2.75, 5.2]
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
