# source_on_line in cautious mode (docs/math.md#cautious-mode): the same source on the straight
# start-goal line, but a GP prior whose risk of unexplored space (CVaR_0.05 of N(0, 400) = 41.3)
# is above alpha, so the robot trusts nothing it has not sensed. It plans only inside the set
# its readings certify (r_beta <= alpha - 1.46), to that set's frontier nearest the goal by
# cost-to-go, arriving there at rest; the set grows as it senses, and it bends round the source
# where the readings rise. Without the risk factor it drives through the peak (g = 100).
name: source_on_line_cautious
description: point robot, a source on the straight start-goal line, cautious mode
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
  signal_variance: 400
  length_scale: 1.0
risk:
  metric: cvar
  beta: 0.05
  alpha: 30
  gamma: 0.1
  mode: cautious
planner:
  type: igpmp2
expect:
  risk_matters: true
