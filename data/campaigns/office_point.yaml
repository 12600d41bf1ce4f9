# Office, point robot: the family of office_car for the point robot (base scenario
# data/campaigns/scenarios/office_point.yaml): start and goal at the two ends of the main
# corridor of data/maps/office.yaml, one source on the cross junction half way, so the short
# route crosses it and the safe route is the longer loop by the west, north and east
# corridors. alpha 30, CVaR beta 0.05; BIT* too.
name: office_point
description: point robot, map_server office, a source on the junction of the direct corridor, a longer loop, alpha 30, CVaR beta 0.05
base_scenario: scenarios/office_point.yaml
episodes: 50
seed: 4
start:
  position: {min: [1.2, 4.7], max: [1.6, 5.3]}
  clearance: 0.3
goal:
  position: {min: [12.4, 4.7], max: [12.8, 5.3]}
  clearance: 0.3
min_distance: 10.0
hazard:
  sources: 1
  centre: {min: [6.2, 4.6], max: [7.8, 5.4]}
  gain: {min: 60, max: 120}
  width: {min: [0.8, 0.8], max: [1.2, 1.2]}
  orbit_radius: 0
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
