# Detour, car: an open 12 m x 10 m field with two central obstacles, a circle above the
# straight start-goal line and a rectangle below it (base scenario
# data/campaigns/scenarios/detour_car.yaml). Start and goal are drawn on the left and right
# edges, one source is drawn in the gap between the obstacles with its peak within 0.6 m of
# the straight line, so the short route crosses it and the planner must detour: the upper
# detour is narrowed by the circle (the hazard and the obstacle squeeze it), the lower one is
# wider. alpha 10, CVaR beta 0.2.
name: detour_car
description: car, a source on the straight line between two obstacles, one detour narrowed, alpha 10, CVaR beta 0.2
base_scenario: scenarios/detour_car.yaml
episodes: 50
seed: 3
start:
  position: {min: [0.8, 4.0], max: [1.8, 5.6]}
  heading: towards_goal
  clearance: 0.3
goal:
  position: {min: [10.2, 4.0], max: [11.2, 5.6]}
  heading: towards_goal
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
  - name: oracle
    planner: {type: oracle}
