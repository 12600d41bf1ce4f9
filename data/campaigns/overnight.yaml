# Overnight: the point-robot family of point_small, wider (1-4 sources, gains 40-150, wider
# and narrower sources) and 1000 episodes, crossed with nine planner settings, among them
# VaR, a looser CVaR level, BIT* with a larger iteration cap and BIT* without risk (shortest
# path). About 2 h on 2 cores; resumable, so it can be stopped and restarted at will.
name: overnight
description: point robot, 1-4 random sources near the start-goal line, alpha 30; nine planner settings
base_scenario: ../scenarios/source_on_line.yaml
episodes: 1000
seed: 2024
start:
  position: {min: [0.5, 0.5], max: [2.0, 9.5]}
goal:
  position: {min: [8.0, 0.5], max: [9.5, 9.5]}
min_distance: 6.5
hazard:
  sources: {min: 1, max: 4}
  centre: {min: [2.5, 1.0], max: [7.5, 9.0]}
  gain: {min: 40, max: 150}
  width: {min: [0.6, 0.6], max: [1.5, 1.5]}
  phase: {min: 0, max: 1}
  near_line: 1.0
variants:
  - name: cvar
    planner: {type: igpmp2}
    risk: {enabled: true, metric: cvar, beta: 0.05, gradient: exact}
  - name: cvar_conservative
    planner: {type: igpmp2}
    risk: {enabled: true, metric: cvar, beta: 0.05, gradient: conservative}
  - name: cvar_beta0.2
    planner: {type: igpmp2}
    risk: {enabled: true, metric: cvar, beta: 0.2, gradient: exact}
  - name: var
    planner: {type: igpmp2}
    risk: {enabled: true, metric: var, beta: 0.05, gradient: exact}
  - name: neutral
    planner: {type: igpmp2}
    risk: {enabled: true, metric: expectation}
  - name: unaware
    planner: {type: igpmp2}
    risk: {enabled: false}
  - name: bitstar
    planner:
      type: bitstar
      bitstar: {max_iterations: 4000, budget_s: 300}
    risk: {enabled: true, metric: cvar, beta: 0.05}
  - name: bitstar_length
    planner:
      type: bitstar
      bitstar: {max_iterations: 4000, budget_s: 300}
    risk: {enabled: false}
  - name: oracle
    planner: {type: oracle}
