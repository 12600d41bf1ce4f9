# Cautious mode on its well-specified case: the hazard is a draw from the GP prior itself
# (s_f^2 = 400, l = 1), so the prior risk of unexplored space, CVaR_0.05 of N(0, 400) = 41.3, is
# above alpha = 30 and only what the robot has sensed can be certified. The base scenario of
# data/campaigns/prior_point.yaml, which draws a new field (hazard.prior_sample.seed) per episode.
name: prior_point
description: point robot, 6 m x 6 m, hazard drawn from the GP prior, cautious mode
seed: 1
world:
  min: [0, 0]
  max: [6, 6]
robot:
  type: point
  spheres:
    - radius: 0.2
      offset: [0, 0]
start:
  position: [1, 1]
goal:
  position: [5, 5]
duration: 12
hazard:
  prior_sample: {features: 500, seed: 1}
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
  mode: cautious
planner:
  type: igpmp2
expect:
  risk_matters: true
