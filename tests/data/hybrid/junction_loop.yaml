# Base scenario of the junction_point campaign: a point robot crosses a map_server cross
# junction (data/maps/junction.yaml, 12 m x 12 m, 1.6 m roads) from the west arm to the east
# arm. A hazard source sits on the junction, so the straight route crosses it; the north or
# south half of the ring road around the junction is the longer loop. alpha 30, CVaR beta 0.05.
name: hybrid_junction_loop
description: the short route through the junction crosses a source, the ring road avoids it
seed: 5
map:
  map_server: ../../../data/maps/junction.yaml
robot:
  type: point
  spheres:
    - radius: 0.2
      offset: [0, 0]
start:
  position: [1.6, 6.0]
goal:
  position: [10.4, 6.0]
duration: 11
hazard:
  sources:
    - centre: [6, 6]
      gain: 90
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
  type: hybrid
  # A budget no test machine reaches (sanitiser builds included): the run must not depend on timing.
  hybrid: {time_budget_s: 60}
outputs:
  animation: false
expect:
  risk_matters: true
