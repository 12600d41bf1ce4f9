# Every key of the schema, each set away from its default (test_scenario.cpp checks them all).
name: full_fixture
description: Car among three kinds of obstacle, two hazard sources, BIT* settings too.
seed: 18446744073709551615
world:
  min: [-2, -1]
  max: [12, 9]
  resolution: 0.1
map:
  circles:
    - {centre: [5, 4], radius: 1.0}
  rectangles:
    - {centre: [8, 2], size: [1, 2], yaw: 0.5}
  polygons:
    - vertices: [[1, 6], [3, 6], [2, 8]]
robot:
  type: car
  spheres:
    - {radius: 0.3, offset: [0.25, 0]}
    - {radius: 0.25, offset: [-0.25, 0]}
  max_speed: 1.5
start: {position: [0, 0], heading: 0.7}
goal:
  position: [10, 8]
  heading: -1.5
goal_tolerance: 0.4
duration: 25
hazard:
  sources:
    - {gain: 80, centre: [4, 6], width: [1.2, 0.8], phase: 0.25, orbit_radius: 1.0}
    - {centre: [9, 5]}
sensor: {noise_variance: 0.3, spacing: 0.2}
gp: {signal_variance: 200, length_scale: 1.5, noise_variance: 0.4, fit_period: 10}
risk:
  enabled: false  # risk-unaware: replay exits 1 by design, its max g is above expect.max_hazard
  metric: var
  beta: 0.2
  alpha: 10
  gamma: 0.5
  gradient: conservative
  sigma: 0.05
planner:
  type: igpmp2  # bitstar plans for the point robot only; planner.bitstar is read, not used
  igpmp2:
    intervals: 80
    qc: 2.0
    obstacle_sigma: 0.05
    obstacle_epsilon: 0.2
    interpolation_points: 7
    nonholonomic_sigma: 0.002
    velocity_sigma: 0.3
    max_iterations: 40
    linear_solver: dense_qr
  bitstar:
    budget_s: 1.5
    max_iterations: 500
    edge_resolution: 0.02
    trigger_beta: 0.1
    samples_per_batch: 200
outputs:
  snapshots: [0, 5, 12]
  animation: true
  field_resolution: 0.25
expect:
  max_hazard: 12.5
  risk_matters: true
