# Point robot on a 6 m x 6 m field whose hazard is a fresh draw from the GP prior in every
# episode (s_f^2 = 400, l = 1: the well-specified case of the hazard model, where about 7 % of
# the field lies above alpha = 30 in patches of a length scale). Cautious mode against the
# paper's optimistic mode, which needs a prior risk under alpha to move at all (s_f^2 = 196,
# prior risk 28.9) and so runs on a belief that understates the field, and the oracle
# (docs/results.md, "Cautious mode"). About 6 minutes with --threads 2.
name: prior_point
description: point robot, hazard drawn from the GP prior, alpha 30, CVaR beta 0.05
base_scenario: scenarios/prior_point.yaml
episodes: 200
seed: 1
start:
  position: {min: [0.5, 0.5], max: [1.5, 1.5]}
goal:
  position: {min: [4.5, 4.5], max: [5.5, 5.5]}
min_distance: 4.0
# The trade-off (docs/results.md): the prior's s_f^2 and beta varied for both modes. Cautious
# mode needs c_beta * s_f > alpha (s_f^2 > 212 at beta 0.05, > 459 at beta 0.2); s_f^2 = 250
# understates the field's 400.
variants:
  - name: cautious
    planner: {type: igpmp2}
    risk: {mode: cautious}
  - name: cautious_s250
    planner: {type: igpmp2}
    risk: {mode: cautious}
    gp: {signal_variance: 250}
  - name: cautious_s900
    planner: {type: igpmp2}
    risk: {mode: cautious}
    gp: {signal_variance: 900}
  - name: cautious_s900_b20
    planner: {type: igpmp2}
    risk: {mode: cautious, beta: 0.2}
    gp: {signal_variance: 900}
  - name: optimistic
    planner: {type: igpmp2}
    risk: {mode: optimistic}
    gp: {signal_variance: 196}
  - name: optimistic_s100
    planner: {type: igpmp2}
    risk: {mode: optimistic}
    gp: {signal_variance: 100}
  - name: oracle
    planner: {type: oracle}
