# Junction, car: the map_server cross junction of data/maps/junction.yaml (12 m x 12 m, 1.6 m
# roads, a square ring road around the junction; base scenario
# data/campaigns/scenarios/junction_car.yaml). Start and goal are drawn in the west and east
# arms, one source is drawn on the junction (peak within 0.6 m of the straight line), so the
# straight route crosses it and the safe routes are the north or south half of the ring.
# alpha 10, CVaR beta 0.2.
name: junction_car
description: car, map_server cross junction inside a ring road, a source on the junction, alpha 10, CVaR beta 0.2
base_scenario: scenarios/junction_car.yaml
episodes: 50
seed: 5
start:
  position: {min: [1.1, 5.7], max: [2.4, 6.3]}
  heading: towards_goal
  clearance: 0.3
goal:
  position: {min: [9.6, 5.7], max: [10.9, 6.3]}
  heading: towards_goal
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
  - name: oracle
    planner: {type: oracle}
