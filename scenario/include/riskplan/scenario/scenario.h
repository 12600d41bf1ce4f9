#pragma once
// Scenario files (docs/scenarios.md): one YAML file describes a whole run — world, obstacles,
// robot, start and goal, hazard, sensor, GP, risk, planner, outputs and what the run is
// expected to show. Loading is strict: unknown keys, wrong types, non-finite numbers and
// out-of-range values are errors, each reported as one line `file:line:col: key.path: message`.
//
// Use:
//   Scenario scenario = loadScenario(path);  // parse + value checks (throws ScenarioError)
//   World world = buildWorld(scenario);      // rasterise the primitives / take the map
//   validateScenario(scenario, world);       // start and goal clear and inside the bounds

#include <ceres/types.h>

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "riskplan/core/hazard_field.h"
#include "riskplan/core/occupancy_grid.h"
#include "riskplan/core/robot_model.h"
#include "riskplan/core/world.h"
#include "riskplan/gp/gaussian_process.h"
#include "riskplan/gp/risk_cost.h"
#include "riskplan/optim/bitstar_planner.h"
#include "riskplan/optim/hybrid_planner.h"
#include "riskplan/optim/trajectory_optimizer.h"
#include "riskplan/scenario/input_error.h"

namespace riskplan {

// The library's defaults, which the scenario keys of the planners and risk share.
inline const OptimizerSettings& defaultOptimizerSettings() {
  static const OptimizerSettings defaults;
  return defaults;
}

// `world:` — the rectangle the robot must stay in and the grid the SDF is built on.
struct ScenarioWorld {
  WorldBounds bounds;        // m; required for primitive maps, the map's extent for map_server
  double resolution = 0.05;  // m per cell; a map_server map brings its own
};

// `map:` — either primitives or a map_server map, never both.
struct ScenarioMap {
  ObstacleSet obstacles;   // circles, rectangles, polygons, rasterised at world.resolution
  std::string map_server;  // resolved path of the map_server YAML, empty for primitives
  OccupancyGrid grid;      // the map_server map as loaded by loadScenario (width 0 otherwise)
};

// `robot:`
struct ScenarioRobot {
  RobotType type = RobotType::kPoint;
  std::vector<BodySphere> spheres{BodySphere{}};  // one sphere of radius 0.2 m at the origin
  std::optional<double> max_speed_mps;            // no limit when absent
  // Speed the horizon is re-timed at when a detour lengthens the path (flexible arrival);
  // absent: max_speed, or else the straight start–goal distance over duration.
  std::optional<double> nominal_speed_mps;
  double max_turn_rate_radps = 3.0;    // car: the plan check's |θ̇| limit
  double max_deceleration_mps2 = 1.0;  // braking, for the stopping distance
};

// `start:` / `goal:`
struct ScenarioPose {
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  // m, world frame
  double heading_rad = 0.0;                            // car only
};

// `sensor:` — hazard readings z = g(p) + ε, ε ~ N(0, noise_variance).
struct ScenarioSensor {
  double noise_variance = 0.5;  // σ_n², hazard units²
  double spacing = 0.0;         // m between readings along the executed path; 0 = one per state
};

// `gp:`
struct ScenarioGp {
  // noise_variance defaults to sensor.noise_variance. s_f² defaults to 196, not the library's
  // 400: with the default α = 30 and CVaR at β = 0.05 the prior risk of unexplored space is
  // then 2.06·14 = 28.9 < α, so a scenario that leaves gp out can move (400 gives 41.3 > α:
  // every unsensed place counts as unsafe and the robot creeps until its time is up).
  GpHyperparameters hyperparameters = [] {
    GpHyperparameters defaults;
    defaults.signal_variance = 196.0;
    return defaults;
  }();
  int fit_period = 0;                 // 0: fixed hyperparameters; k > 0: refit every k samples
};

// `risk:`
struct ScenarioRisk {
  bool enabled = true;      // false: a risk-unaware run (obstacles and smoothness only)
  RiskCostParameters cost;  // metric, beta, alpha, gamma, gradient
  double sigma = defaultOptimizerSettings().risk_sigma;  // σ_risk of the residual (f − 1)/σ_risk
  // α_plan ≤ α: the knee of the planners' risk cost, below the plan check's bound α so plans
  // keep a margin. Absent: see alphaPlan().
  std::optional<double> alpha_plan;
  bool check_whole_plan = true;  // `check: whole_plan | execution`, the plan check's span
  // PlanCheckSettings::forecast_bias_window: readings whose mean innovation is added to r_β on
  // the next move (0 = off). 10: one metre of readings at the shipped 0.1 m spacing.
  int forecast_bias_window = 10;
  // PlanCheckSettings::growth_forecast_floor: the forecast's rise uphill grows exponentially
  // with the log-slope ∂_u μ / max(μ, floor·α) (0 = the linear forecast).
  double growth_forecast_floor = 0.25;
  // PlanCheckSettings::stop_evidence: the robot's stopping point needs σ ≤ stop_evidence·s_f
  // (0 = off): it may not count on the prior alone for where it would halt. 0.5 by measurement
  // (docs/results.md#the-safety-monitor-and-stopping-on-evidence-by-default).
  double stop_evidence = 0.5;
  // `mode: optimistic | cautious`. Optimistic (the paper's): unexplored space carries the prior's
  // risk, under α, and is trusted. Cautious: the prior's risk is above α, and the robot only plans
  // inside the certified set {r_β ≤ α − δ} (docs/math.md#cautious-mode).
  bool cautious = false;
};

// The default α_plan's margin below α, max(0.1 g, min(3δ, g − δ)) with g = α − prior risk and
// δ = executionMargin (alphaPlan()).
constexpr double kAlphaPlanMarginFraction = 0.1;
constexpr double kAlphaPlanExecutionMargins = 3.0;

enum class PlannerKind { kIgpmp2, kBitStar, kHybrid };
// "igpmp2", "bitstar", "hybrid": the names of `planner.type`.
inline const char* toString(PlannerKind kind) {
  switch (kind) {
    case PlannerKind::kIgpmp2: return "igpmp2";
    case PlannerKind::kBitStar: return "bitstar";
    case PlannerKind::kHybrid: return "hybrid";
  }
  return "?";
}
// Whether the planner is iGPMP2 underneath (its Ceres problem, support states and decisions).
inline bool usesIgpmp2(PlannerKind kind) { return kind != PlannerKind::kBitStar; }

// `planner.igpmp2:` — the keys of the optimiser's OptimizerSettings (optim/trajectory_optimizer.h)
// that a scenario may set, with its defaults: the library and a scenario file give the same
// planner. optimizerSettings() (scenario_runner.h) maps them back.
struct Igpmp2Settings {
  int intervals = defaultOptimizerSettings().num_intervals;  // N: N + 1 support states, Δ = T/N
  double qc = 1.0;  // Qc = qc·I (OptimizerSettings' empty Qc is the identity)
  double obstacle_sigma = defaultOptimizerSettings().obstacle_sigma;        // σ_obs
  double obstacle_epsilon = defaultOptimizerSettings().obstacle_epsilon_m;  // ε, m
  int interpolation_points = defaultOptimizerSettings().interpolation_points;
  double nonholonomic_sigma = defaultOptimizerSettings().nonholonomic_sigma;  // σ_nh (car)
  double velocity_sigma = defaultOptimizerSettings().speed_sigma;  // m/s, speed-limit hinge
  int max_iterations = defaultOptimizerSettings().max_iterations;  // Ceres iterations per solve
  ceres::LinearSolverType linear_solver = defaultOptimizerSettings().linear_solver;
  // Wall-clock budget of each planning call (IncrementalPlannerSettings::replan_budget_s);
  // unset = unbounded (the only reproducible setting).
  std::optional<double> replan_budget_s;
};

// `planner.bitstar:` — the keys of BitStarPlannerSettings (optim/bitstar_planner.h), with its
// defaults.
struct BitStarSettings {
  double budget_s = BitStarPlannerSettings{}.budget_s;  // T, wall-clock budget per (re)plan
  int max_iterations = BitStarPlannerSettings{}.max_iterations;  // 0: budget only
  double edge_resolution = RiskLineIntegralSettings{}.resolution_m;  // m between risk samples
  // β′ < risk.beta of the replanning trigger; the loader sets kDefaultTriggerBetaFraction · β.
  double trigger_beta = kDefaultTriggerBetaFraction * RiskCostParameters{}.beta;
  int samples_per_batch = static_cast<int>(BitStarPlannerSettings{}.samples_per_batch);
};

// `planner.hybrid:` — the global search and its events (HybridPlannerSettings,
// optim/hybrid_planner.h), with its defaults; the per-step replans take planner.igpmp2.
struct HybridSettings {
  int candidates = HybridDefaults::kCandidates;        // homotopy classes per search
  double resolution = HybridDefaults::kResolutionM;    // m, the search grid
  double time_budget_s = HybridDefaults::kTimeBudgetS; // per search, a safety net
  double margin = HybridDefaults::kMarginThreshold;    // search when α − max r_β < this; 0: off
  int period = HybridDefaults::kPeriodSteps;           // search every k steps; 0: off
  double switch_ratio = HybridDefaults::kSwitchRatio;  // J_candidate < ratio · J_local
};

// `planner:`
struct ScenarioPlanner {
  PlannerKind type = PlannerKind::kIgpmp2;
  Igpmp2Settings igpmp2;
  BitStarSettings bitstar;
  HybridSettings hybrid;
};

// `outputs:`
struct ScenarioOutputs {
  std::vector<int> snapshot_steps;  // explicit step indices, increasing; used when non-empty
  int snapshot_count = 4;           // evenly spaced snapshots when snapshot_steps is empty
  bool animation = false;
  double field_resolution = 0.1;  // m, grid of the belief/hazard figures
};

// `expect:` — what a run of this scenario should show (checked by tests and reports).
struct ScenarioExpect {
  double max_hazard = 30.0;   // bound on the true hazard along the path; default risk.alpha
  bool risk_matters = false;  // a risk-unaware run of this scenario exceeds alpha
};

struct Scenario {
  std::string name;  // default: the file name without extension
  std::string description;
  std::uint64_t seed = 0;
  ScenarioWorld world;
  ScenarioMap map;
  ScenarioRobot robot;
  ScenarioPose start;            // required
  ScenarioPose goal;             // required
  double goal_tolerance = 0.25;  // m
  double duration_s = 10.0;      // T, total planned time
  double goal_heading_tolerance = 0.5;  // rad, car: |θ − goal θ| for the goal to count as reached
  // The mission ends at this time (s) if the goal is not reached; absent: 3·duration.
  std::optional<double> mission_time_limit_s;
  std::vector<HazardSource> hazard_sources;
  // `hazard.prior_sample:` a field drawn from the GP prior (added to the sources); its
  // signal_variance and length_scale default to the gp section's, so it is well specified.
  std::optional<PriorSampleHazard> hazard_prior_sample;
  ScenarioSensor sensor;
  ScenarioGp gp;
  ScenarioRisk risk;
  ScenarioPlanner planner;
  ScenarioOutputs outputs;
  ScenarioExpect expect;

  std::string file;                                 // as passed to loadScenario
  std::map<std::string, SourceLocation> locations;  // key path → where it was written

  // Where key_path ("risk.beta", "map.circles[2].radius") or, failing that, its nearest
  // written ancestor was written; {file, 0, 0} when none was.
  SourceLocation locate(const std::string& key_path) const {
    return locateKey(file, locations, key_path);
  }
};

// Parses and checks a scenario file; relative paths inside it are resolved against its
// directory, and a map_server map is loaded here (so every file error has a line).
// Throws ScenarioError for every problem: missing/empty/unreadable file, YAML syntax,
// unknown or duplicate keys, wrong types, non-finite numbers, values out of range.
Scenario loadScenario(const std::string& path);

// The scenario as a scenario file: every value written out (defaults too), numbers in their
// shortest exact form and a map_server path made absolute, so loadScenario of the text gives
// the same struct and the same run. `header` becomes the file's leading comment lines.
std::string scenarioYaml(const Scenario& scenario, const std::string& header = "");

// The range and consistency checks loadScenario applies after parsing, for scenarios built
// or edited in code. Throws ScenarioError located through scenario.locate().
void checkScenarioValues(const Scenario& scenario);

// What will run but slowly (docs/scenarios.md, size limits): one line per warning,
// "file:line:col: key.path: warning: message". Empty for the shipped scenarios.
std::vector<std::string> scenarioWarnings(const Scenario& scenario);

// r_β of the GP prior N(0, s_f²): the risk the belief assigns to unexplored space.
double priorRisk(const Scenario& scenario);

// Cautious mode's certified-set grid: a tenth of the GP length scale (about one reading the
// certified radius can be as small as 0.3 ℓ, so coarser cells leave the robot's own cell
// alone in its set), and its margin δ = min(c_β σ_n, 0.05 α) below α — the r_β a reading's own
// noise leaves at a sensed point, capped so a noisy sensor does not shrink the set to nothing.
double cautiousResolution(const Scenario& scenario);
double cautiousMargin(const Scenario& scenario);
// The plan check's execution margin δ = c_β·σ_n: r_β of one reading's noise alone
// (PlanCheckSettings::execution_margin).
double executionMargin(const Scenario& scenario);

// What the file amounts to, for `riskplan validate --explain`: one line each for the world and
// its grid, every hazard source's peak (its centre moved by orbit_radius at its phase — the
// centre is not where the peak is), the prior risk of unexplored space against α, and the
// run's estimated sizes (steps, GP samples).
std::vector<std::string> scenarioExplanation(const Scenario& scenario);

// World of the scenario: the map_server grid, or the primitives rasterised over the bounds
// at world.resolution (a cell is occupied when its centre is inside a primitive); the SDF is
// built from that grid; bounds are the scenario's.
World buildWorld(const Scenario& scenario);

RobotModel buildRobot(const Scenario& scenario);

// q for the robot type: point [x, y], car [x, y, θ].
Eigen::VectorXd toConfiguration(const ScenarioPose& pose, RobotType type);

// Start and goal: position inside the bounds, every body sphere inside the bounds and clear
// of every occupied cell (the dense collision check). Throws ScenarioError at the start/goal
// key.
void validateScenario(const Scenario& scenario, const World& world);

}  // namespace riskplan
