# Point robot on a 6 m x 6 m field whose hazard is a fresh draw from the GP prior in every
# episode (s_f^2 = 400, l = 1: the well-specified case of the hazard model, where about 7 % of
# the field lies above alpha = 30 in patches of a length scale). Cautious mode against the
# paper's optimistic mode, which needs a prior risk under alpha to move at all (s_f^2 = 196,
# prior risk 28.9) and so runs on a belief that understates the field, and the oracle
# (docs/results.md, "Cautious mode").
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
variants:
  - name: cautious
    planner: {type: igpmp2}
    risk: {mode: cautious}
  - name: optimistic
    planner: {type: igpmp2}
    risk: {mode: optimistic}
    gp: {signal_variance: 196}
  - name: oracle
    planner: {type: oracle}
