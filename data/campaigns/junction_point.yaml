# Junction, point robot: the family of junction_car for the point robot (base scenario
# data/campaigns/scenarios/junction_point.yaml): start and goal in the west and east arms of
# data/maps/junction.yaml, one source on the junction, so the straight route crosses it and
# the safe routes are the north or south half of the ring road. alpha 30, CVaR beta 0.05;
# BIT* too.
name: junction_point
description: point robot, map_server cross junction inside a ring road, a source on the junction, alpha 30, CVaR beta 0.05
base_scenario: scenarios/junction_point.yaml
episodes: 50
seed: 5
start:
  position: {min: [1.1, 5.7], max: [2.4, 6.3]}
  clearance: 0.3
goal:
  position: {min: [9.6, 5.7], max: [10.9, 6.3]}
  clearance: 0.3
min_distance: 7.0
hazard:
  sources: 1
  centre: {min: [5.4, 5.4], max: [6.6, 6.6]}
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
