# Office, car: the map_server office floor of data/maps/office.yaml (14 m x 10 m, 1.6 m
# corridors; base scenario data/campaigns/scenarios/office_car.yaml). Start and goal are drawn
# at the west and east ends of the main corridor, one source is drawn on the cross junction
# half way (peak within 0.6 m of the straight start-goal line), so the short route crosses the
# hazard and the only safe route is the longer loop by the west, north and east corridors
# (about 19 m against 11.6 m). Tests whether the closed loop finds a different homotopy class
# instead of squeezing past the source inside the corridor. alpha 10, CVaR beta 0.2.
name: office_car
description: car, map_server office, a source on the junction of the direct corridor, a longer loop, alpha 10, CVaR beta 0.2
base_scenario: scenarios/office_car.yaml
episodes: 50
seed: 4
start:
  position: {min: [1.2, 4.7], max: [1.6, 5.3]}
  heading: towards_goal
  clearance: 0.3
goal:
  position: {min: [12.4, 4.7], max: [12.8, 5.3]}
  heading: towards_goal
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
  - name: oracle
    planner: {type: oracle}
