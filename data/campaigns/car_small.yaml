# The car of the paper's experiment 2 (central obstacle, alpha 10, CVaR beta 0.2): 50 episodes
# with start and goal drawn on either side of the obstacle and 1-2 hazard sources drawn around
# it, at least one peak within 1 m of the straight start-goal line, crossed with five iGPMP2
# settings (BIT* plans for the point robot only). Runs in a few minutes on 2 cores.
name: car_small
description: car, central obstacle, 1-2 random sources near the start-goal line, alpha 10, CVaR beta 0.2
base_scenario: ../scenarios/experiment2_car.yaml
episodes: 50
seed: 2
start:
  position: {min: [0.8, 2.0], max: [2.0, 8.0]}
  heading: towards_goal
  clearance: 0.3
goal:
  position: {min: [8.0, 2.0], max: [9.2, 8.0]}
  heading: towards_goal
  clearance: 0.3
min_distance: 6.0
hazard:
  sources: {min: 1, max: 2}
  centre: {min: [3.5, 2.0], max: [6.5, 8.0]}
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
  - name: oracle
    planner: {type: oracle}
