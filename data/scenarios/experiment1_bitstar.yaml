# The paper's experiment 1: a point robot crosses an obstacle-free area with two hazard
# sources, from the bottom-left to the top-right corner, avoiding g > 30 (alpha) with CVaR at
# beta = 0.05, gamma = 0.1, sensor noise 0.5, BIT* with a 3 s replanning budget and the
# event trigger. The iteration cap binds long before the budget, so runs are reproducible.
name: experiment1_bitstar
description: paper experiment 1 (point robot, two sources, alpha 30, CVaR beta 0.05, BIT*)
seed: 1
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
duration: 10
hazard:
  sources:
    # phase 0: each peak sits 1.5 m above its centre, at (3.5, 4.5) and (6.5, 5.5).
    - centre: [3.5, 3.0]
    - centre: [6.5, 4.0]
sensor:
  noise_variance: 0.5
gp:
  # 196 rather than the paper's 400: with 400 the prior CVaR of unexplored space (41.3) is
  # above alpha, and the safety supervisor then lets the robot go nowhere it has not sensed.
  signal_variance: 196
  length_scale: 1.0
risk:
  metric: cvar
  beta: 0.05
  alpha: 30
  # BIT* plans once per trigger and its plan rides just under the contour it saw then; the
  # supervisor holds the next move and the stopping distance to alpha, not the far plan.
  check: execution
  gamma: 0.1
planner:
  type: bitstar
  bitstar:
    budget_s: 3
    max_iterations: 5000
    # beta/2 rather than the paper's "extreme tail" 0.01: with 0.01 the trigger fires late
    # and 2 of 12 seeds overshoot alpha (measured in the BIT* experiment tests).
    trigger_beta: 0.025
outputs:
  animation: true
expect:
  risk_matters: true
