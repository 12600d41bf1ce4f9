# Point robot, obstacle-free 10 m x 10 m field: 60 episodes with 1-3 hazard sources drawn so
# that at least one peak lies within 1 m of the straight start-goal line, crossed with six
# planner settings. Runs in a few minutes on 2 cores (docs/results.md).
name: point_small
description: point robot, 1-3 random sources near the start-goal line, alpha 30, CVaR beta 0.05
base_scenario: ../scenarios/source_on_line.yaml
episodes: 60
seed: 1
start:
  position: {min: [0.5, 0.5], max: [2.0, 9.5]}
goal:
  position: {min: [8.0, 0.5], max: [9.5, 9.5]}
min_distance: 6.5
hazard:
  sources: {min: 1, max: 3}
  centre: {min: [3.0, 1.5], max: [7.0, 8.5]}
  gain: {min: 60, max: 120}
  width: {min: [0.8, 0.8], max: [1.2, 1.2]}
  phase: {min: 0, max: 1}
  near_line: 1.0
variants:
  - name: cvar
    planner: {type: igpmp2}
    risk: {enabled: true, metric: cvar, gradient: exact}
  - name: cvar_conservative
    planner: {type: igpmp2}
    risk: {enabled: true, metric: cvar, gradient: conservative}
  - name: neutral
    planner: {type: igpmp2}
    risk: {enabled: true, metric: expectation}
  - name: unaware
    planner: {type: igpmp2}
    risk: {enabled: false}
  - name: bitstar
    planner:
      type: bitstar
      # An iteration cap that binds long before the budget: reproducible runs.
      bitstar: {max_iterations: 1500, budget_s: 60}
    risk: {enabled: true, metric: cvar}
  - name: oracle
    planner: {type: oracle}
