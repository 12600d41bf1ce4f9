# A point robot crosses an obstacle-free area; one hazard source sits right on the straight
# line from start to goal. Planning without the risk factor drives through the peak (g ≈ 100);
# risk-aware iGPMP2 learns the rising hazard from its own samples and bends around it.
name: source_on_line
description: point robot, obstacle-free, a source on the straight start-goal line
seed: 11
world:
  min: [0, 0]
  max: [10, 10]
robot:
  type: point
  spheres:
    - radius: 0.2
      offset: [0, 0]
start:
  position: [1, 1]
goal:
  position: [9, 9]
duration: 12
hazard:
  sources:
    # phase 0: the peak sits 1.5 m above the centre, at (5, 5).
    - centre: [5, 3.5]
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
