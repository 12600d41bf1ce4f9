# Detour, point robot: the family of detour_car for the point robot
# (data/campaigns/scenarios/detour_point.yaml): an open 12 m x 10 m field with a circle above and a
# rectangle below the straight start-goal line, one source drawn in the gap between them with
# its peak within 0.6 m of the line; the upper detour is narrowed by the circle, the lower one
# is wider. alpha 30, CVaR beta 0.05; BIT* too.
name: detour_point
description: point robot, a source on the straight line between two obstacles, one detour narrowed, alpha 30, CVaR beta 0.05
base_scenario: scenarios/detour_point.yaml
episodes: 50
seed: 3
start:
  position: {min: [0.8, 4.0], max: [1.8, 5.6]}
  clearance: 0.3
goal:
  position: {min: [10.2, 4.0], max: [11.2, 5.6]}
  clearance: 0.3
min_distance: 8.0
hazard:
  sources: 1
  centre: {min: [4.8, 4.0], max: [7.2, 5.6]}
  gain: {min: 60, max: 120}
  width: {min: [0.8, 0.8], max: [1.2, 1.2]}
  phase: {min: 0, max: 1}
  orbit_radius: {min: 0, max: 0.5}
  near_line: 0.6
variants:
  - name: cvar
    planner: {type: igpmp2}
    risk: {enabled: true, metric: cvar, gradient: exact}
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
