// Value checks of a parsed (or coded) Scenario, the run-size budget and its warnings, and the
// `validate --explain` summary. Every failure is located through Scenario::locate, so an error
// in a value names the line it was written on.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "riskplan/core/format.h"
#include "riskplan/gp/risk_metric.h"
#include "riskplan/scenario/scenario.h"
#include "riskplan/scenario/text_input.h"
#include "scenario_limits.h"

namespace riskplan {
namespace {

using namespace scenario_limits;

constexpr int kMaxSupportStates = 100000;
// Random Fourier features of a prior-sample hazard: each reading and figure cell costs M cosines.
constexpr int kMaxPriorSampleFeatures = 100000;
constexpr int kMaxHybridCandidates = 16;  // each is one iGPMP2 batch solve per search
constexpr int kMaxForecastBiasWindow = 100000;  // readings (more than any mission holds)

// The run budget (docs/scenarios.md, "Size limits"): what one replay may need, about 2 GB of
// memory. Each limit is on the product that decides memory or time, estimated from the file
// alone; a value past a kMax* is an error, past a kWarn* a warning (slow but runs).
constexpr double kControlPeriodS = 0.01;         // SimulatorSettings::control_period_s
constexpr double kMaxSimulatorSteps = 1e6;       // executed states: mission time / 10 ms
constexpr double kReferencePointsPerInterval = 21;  // IncrementalPlannerSettings, + the support
constexpr double kMaxStoredPlanSamples = 1e7;    // every step keeps its remaining plan
constexpr double kMaxResidualBlocks = 1e6;       // Ceres residual blocks of one window
constexpr double kWarnResidualBlocks = 1e5;
constexpr double kMaxSphereChecks = 5e6;         // (states × checks) × spheres per window
constexpr double kWarnSphereChecks = 1e6;
constexpr int kMaxInterpolationPoints = 1000;
constexpr std::size_t kMaxSpheres = 10000;
constexpr std::size_t kWarnSpheres = 100;
constexpr int kMaxSamplesPerBatch = 100000;
constexpr int kWarnSamplesPerBatch = 10000;
constexpr double kWarnBudgetS = 60.0;            // BIT* per (re)plan, with no iteration cap
constexpr double kMaxEdgeSamples = 1e6;          // world diagonal / edge_resolution
constexpr double kWarnEdgeSamples = 1e4;
constexpr double kMaxGpSamples = 5000;           // GP Cholesky factor: n² doubles, twice
constexpr double kWarnGpSamples = 1000;
constexpr int kMaxBitStarSteps = 2000;           // the episode's step cap for BIT*
constexpr double kBitStarStepM = 0.25;           // BitStarPlannerSettings::step_distance_m
constexpr double kMaxFieldCellSteps = 1e8;       // belief field cells written × steps
constexpr double kWarnFieldCellSteps = 1e7;
constexpr int kMaxSnapshots = 1000;
constexpr int kWarnIterations = 1000;
constexpr double kWarnBeta = 1e-6;

// A count: exact up to 10⁹, then three significant digits.
std::string formatCount(double value) {
  return value < 1e9 ? formatFixed(value, 0) : formatSignificant(value, 3);
}

// Value checks on the struct, each failure located through Scenario::locate.
class Checker {
 public:
  explicit Checker(const Scenario& scenario) : scenario_(scenario) {}

  [[noreturn]] void fail(const std::string& path, const std::string& message) const {
    throw ScenarioError(scenario_.locate(path), path, message);
  }
  void require(bool ok, const std::string& path, const std::string& message) const {
    if (!ok) fail(path, message);
  }
  void finite(double value, const std::string& path) const {
    require(std::isfinite(value), path, "must be a finite number, got " + formatNumber(value));
  }
  void finite(const Eigen::Vector2d& value, const std::string& path) const {
    for (int i = 0; i < 2; ++i) finite(value[i], elementPath(path, i));
  }
  void positive(double value, const std::string& path) const {
    finite(value, path);
    require(value > 0.0, path, "must be > 0, got " + formatNumber(value));
  }
  void nonNegative(double value, const std::string& path) const {
    finite(value, path);
    require(value >= 0.0, path, "must be >= 0, got " + formatNumber(value));
  }
  void inRange(double value, double lo, double hi, bool open, const std::string& path,
               const std::string& range_text) const {
    const bool inside = open ? (value > lo && value < hi) : (value >= lo && value <= hi);
    require(inside, path, "must be in " + range_text + ", got " + formatNumber(value));
  }
  void atLeast(int value, int lo, const std::string& path) const {
    require(value >= lo, path,
            "must be >= " + std::to_string(lo) + ", got " + std::to_string(value));
  }
  void atMost(int value, int hi, const std::string& path) const {
    require(value <= hi, path,
            "must be <= " + std::to_string(hi) + ", got " + std::to_string(value));
  }
  void gridSize(const WorldBounds& bounds, double resolution, const std::string& path) const {
    const Eigen::Vector2d extent = bounds.max - bounds.min;
    const double nx = cellsToCover(extent.x(), resolution);
    const double ny = cellsToCover(extent.y(), resolution);
    require(nx <= kMaxCellsPerSide && ny <= kMaxCellsPerSide && nx * ny <= kMaxCells, path,
            formatNumber(resolution) + " m gives a " + formatNumber(nx) + " x " + formatNumber(ny) +
                " grid; at most " + formatNumber(kMaxCellsPerSide) + " cells per side and " +
                formatNumber(kMaxCells) + " in total are allowed");
  }

  void checkAll() const;

 private:
  void checkWorldAndMap() const;
  void checkRobotAndPoses() const;
  void checkHazardSensorGp() const;
  void checkRisk() const;
  void checkPlanner() const;
  void checkOutputsAndExpect() const;
  void checkBudget() const;

  const Scenario& scenario_;
};

// What a run of the scenario will need, estimated from the file (see the kMax* constants).
struct RunEstimate {
  double mission_time_s = 0.0;   // iGPMP2: duration; BIT*: straight line / speed
  double simulator_steps = 0.0;  // executed states
  double steps = 0.0;            // planning steps (one belief field each)
  double stored_plan_samples = 0.0;
  double residual_blocks = 0.0;
  double sphere_checks = 0.0;
  double edge_samples = 0.0;
  double gp_samples = 0.0;
  double field_cells = 0.0;
};

RunEstimate estimateRun(const Scenario& s) {
  RunEstimate e;
  const double straight = (s.goal.position - s.start.position).norm();
  const bool bitstar = s.planner.type == PlannerKind::kBitStar;
  const double spacing = s.sensor.spacing;
  if (bitstar) {
    // As makeBitStar: the speed limit, or the straight line over the duration (at least 0.1).
    const double speed =
        s.robot.max_speed_mps.value_or(std::max(0.1, straight / s.duration_s));
    const double step_m = spacing > 0.0 ? spacing : kBitStarStepM;
    e.mission_time_s = straight / speed;
    e.steps = std::min<double>(kMaxBitStarSteps, std::ceil(straight / step_m) + 1);
    e.stored_plan_samples = 0.0;  // BIT*'s plans are short polylines
  } else {
    const double n = s.planner.igpmp2.intervals;
    e.mission_time_s = s.duration_s;
    e.steps = n + 1;
    e.stored_plan_samples = n * (n + 1) / 2 * kReferencePointsPerInterval;
    const double m = s.planner.igpmp2.interpolation_points;
    e.residual_blocks = n * (2 * m + 3);
    e.sphere_checks = n * (m + 1) * static_cast<double>(s.robot.spheres.size());
  }
  e.simulator_steps = e.mission_time_s / kControlPeriodS;
  // One reading per step, or one per `spacing` of path (at most one per executed state).
  e.gp_samples = spacing > 0.0 ? std::min(e.simulator_steps, straight / spacing) + 1 : e.steps;
  if (bitstar && spacing > 0.0) e.gp_samples = std::max(e.gp_samples, e.steps);
  const Eigen::Vector2d extent = s.world.bounds.max - s.world.bounds.min;
  e.edge_samples = bitstar ? extent.norm() / s.planner.bitstar.edge_resolution : 0.0;
  const double dx = s.outputs.field_resolution;
  e.field_cells = (std::floor(extent.x() / dx) + 1) * (std::floor(extent.y() / dx) + 1);
  return e;
}

void Checker::checkAll() const {
  checkWorldAndMap();
  checkRobotAndPoses();
  checkHazardSensorGp();
  checkRisk();
  checkPlanner();
  checkOutputsAndExpect();
  checkBudget();
}

void Checker::checkBudget() const {
  const Scenario& s = scenario_;
  // run.json and metrics carry the name; JSON needs UTF-8, and the default (the file's stem)
  // or a scenario built in code did not pass the file's UTF-8 check.
  require(firstInvalidUtf8(s.name) == std::string::npos, "name",
          "must be UTF-8 text" + std::string(s.locations.count("name")
                                                 ? ""
                                                 : " (it defaults to the file name; set name)"));
  const RunEstimate e = estimateRun(s);
  auto over = [&](double value, double limit, const std::string& path, const std::string& what) {
    require(value <= limit, path,
            what + " = " + formatCount(value) + " exceeds the run budget of " +
                formatCount(limit) + " (docs/scenarios.md, size limits)");
  };
  const bool bitstar = s.planner.type == PlannerKind::kBitStar;
  if (bitstar && s.robot.max_speed_mps) {
    over(e.simulator_steps, kMaxSimulatorSteps, "robot.max_speed",
         "mission time (straight line / max_speed) / 10 ms control period");
  } else {
    over(e.simulator_steps, kMaxSimulatorSteps, "duration",
         bitstar ? "mission time / 10 ms control period" : "duration / 10 ms control period");
  }
  if (!bitstar) {
    const std::string g = "planner.igpmp2.";
    over(e.stored_plan_samples, kMaxStoredPlanSamples, g + "intervals",
         "stored plan samples (N(N + 1)/2 · 21)");
    atMost(s.planner.igpmp2.interpolation_points, kMaxInterpolationPoints,
           g + "interpolation_points");
    over(e.residual_blocks, kMaxResidualBlocks, g + "interpolation_points",
         "residual blocks per window (N · (2 · interpolation_points + 3))");
    over(e.sphere_checks, kMaxSphereChecks, "robot.spheres",
         "sphere checks per window (N · (interpolation_points + 1) · spheres)");
  }
  require(s.robot.spheres.size() <= kMaxSpheres, "robot.spheres",
          "at most " + std::to_string(kMaxSpheres) + " spheres, got " +
              std::to_string(s.robot.spheres.size()));
  const std::string b = "planner.bitstar.";
  atMost(s.planner.bitstar.samples_per_batch, kMaxSamplesPerBatch, b + "samples_per_batch");
  if (bitstar) {
    over(e.edge_samples, kMaxEdgeSamples, b + "edge_resolution",
         "risk samples along a world-diagonal edge");
  }
  over(e.gp_samples, kMaxGpSamples, s.sensor.spacing > 0.0 ? "sensor.spacing" : "duration",
       "GP samples (mission length / sensor.spacing, at most one per 10 ms)");
  over(e.field_cells * e.steps, kMaxFieldCellSteps, "outputs.field_resolution",
       "belief field cells written (cells · steps)");
  require(s.outputs.snapshot_count <= kMaxSnapshots, "outputs.snapshots",
          "at most " + std::to_string(kMaxSnapshots) + " snapshots, got " +
              std::to_string(s.outputs.snapshot_count));
  require(s.outputs.snapshot_steps.size() <= static_cast<std::size_t>(kMaxSnapshots),
          "outputs.snapshots",
          "at most " + std::to_string(kMaxSnapshots) + " snapshots, got " +
              std::to_string(s.outputs.snapshot_steps.size()));
}

void Checker::checkWorldAndMap() const {
  const ScenarioWorld& world = scenario_.world;
  finite(world.bounds.min, "world.min");
  finite(world.bounds.max, "world.max");
  require((world.bounds.max.array() > world.bounds.min.array()).all(), "world.max",
          "must exceed world.min " + formatPoint(world.bounds.min) + " in x and y, got " +
              formatPoint(world.bounds.max));
  positive(world.resolution, "world.resolution");
  if (scenario_.map.grid.width() == 0) gridSize(world.bounds, world.resolution, "world.resolution");

  const ObstacleSet& obstacles = scenario_.map.obstacles;
  for (std::size_t i = 0; i < obstacles.circles.size(); ++i) {
    const std::string path = elementPath("map.circles", i);
    finite(obstacles.circles[i].centre, path + ".centre");
    positive(obstacles.circles[i].radius, path + ".radius");
  }
  for (std::size_t i = 0; i < obstacles.rectangles.size(); ++i) {
    const std::string path = elementPath("map.rectangles", i);
    const RectangleObstacle& rectangle = obstacles.rectangles[i];
    finite(rectangle.centre, path + ".centre");
    for (int k = 0; k < 2; ++k) positive(rectangle.size[k], elementPath(path + ".size", k));
    finite(rectangle.yaw_rad, path + ".yaw");
  }
  for (std::size_t i = 0; i < obstacles.polygons.size(); ++i) {
    const std::string path = elementPath("map.polygons", i) + ".vertices";
    const std::vector<Eigen::Vector2d>& vertices = obstacles.polygons[i].vertices;
    require(vertices.size() >= 3, path,
            "a polygon needs at least 3 vertices, got " + std::to_string(vertices.size()));
    double twice_area = 0.0;  // shoelace formula
    for (std::size_t k = 0; k < vertices.size(); ++k) {
      finite(vertices[k], elementPath(path, k));
      const Eigen::Vector2d& a = vertices[k];
      const Eigen::Vector2d& b = vertices[(k + 1) % vertices.size()];
      twice_area += a.x() * b.y() - b.x() * a.y();
    }
    require(twice_area != 0.0, path, "the polygon has zero area");
  }
}

void Checker::checkRobotAndPoses() const {
  const ScenarioRobot& robot = scenario_.robot;
  require(!robot.spheres.empty(), "robot.spheres", "the robot needs at least one sphere");
  for (std::size_t i = 0; i < robot.spheres.size(); ++i) {
    const std::string path = elementPath("robot.spheres", i);
    positive(robot.spheres[i].radius, path + ".radius");
    finite(robot.spheres[i].offset, path + ".offset");
  }
  if (robot.max_speed_mps) positive(*robot.max_speed_mps, "robot.max_speed");
  if (robot.nominal_speed_mps) positive(*robot.nominal_speed_mps, "robot.nominal_speed");
  positive(robot.max_turn_rate_radps, "robot.max_turn_rate");
  positive(robot.max_deceleration_mps2, "robot.max_deceleration");
  positive(scenario_.goal_heading_tolerance, "goal.heading_tolerance");
  if (scenario_.mission_time_limit_s) {
    positive(*scenario_.mission_time_limit_s, "mission_time_limit");
    require(*scenario_.mission_time_limit_s >= scenario_.duration_s, "mission_time_limit",
            "must be at least duration = " + formatNumber(scenario_.duration_s) + ", got " +
                formatNumber(*scenario_.mission_time_limit_s));
  }
  for (const auto& [key, pose] :
       {std::pair<std::string, const ScenarioPose*>{"start", &scenario_.start},
        {"goal", &scenario_.goal}}) {
    finite(pose->position, key + ".position");
    finite(pose->heading_rad, key + ".heading");
  }
  positive(scenario_.goal_tolerance, "goal_tolerance");
  positive(scenario_.duration_s, "duration");
}

void Checker::checkHazardSensorGp() const {
  for (std::size_t i = 0; i < scenario_.hazard_sources.size(); ++i) {
    const std::string path = elementPath("hazard.sources", i);
    const HazardSource& source = scenario_.hazard_sources[i];
    positive(source.gain, path + ".gain");
    finite(source.centre, path + ".centre");
    positive(source.width_x, path + ".width[0]");
    positive(source.width_y, path + ".width[1]");
    finite(source.phase, path + ".phase");
    inRange(source.phase, 0.0, 1.0, false, path + ".phase", "[0, 1]");
    nonNegative(source.orbit_radius, path + ".orbit_radius");
  }
  if (scenario_.hazard_prior_sample) {
    const PriorSampleHazard& prior = *scenario_.hazard_prior_sample;
    nonNegative(prior.signal_variance, "hazard.prior_sample.signal_variance");
    positive(prior.length_scale, "hazard.prior_sample.length_scale");
    atLeast(prior.features, 1, "hazard.prior_sample.features");
    atMost(prior.features, kMaxPriorSampleFeatures, "hazard.prior_sample.features");
  }
  nonNegative(scenario_.sensor.noise_variance, "sensor.noise_variance");
  nonNegative(scenario_.sensor.spacing, "sensor.spacing");

  const GpHyperparameters& hyper = scenario_.gp.hyperparameters;
  positive(hyper.signal_variance, "gp.signal_variance");
  positive(hyper.length_scale, "gp.length_scale");
  if (!(hyper.noise_variance > 0.0) && scenario_.locations.count("gp.noise_variance") == 0) {
    fail("gp.noise_variance", "must be > 0, but defaults to sensor.noise_variance = " +
                                  formatNumber(scenario_.sensor.noise_variance) +
                                  "; set gp.noise_variance");
  }
  positive(hyper.noise_variance, "gp.noise_variance");
  atLeast(scenario_.gp.fit_period, 0, "gp.fit_period");
}

void Checker::checkRisk() const {
  const ScenarioRisk& risk = scenario_.risk;
  finite(risk.cost.beta, "risk.beta");
  inRange(risk.cost.beta, 0.0, 1.0, true, "risk.beta", "(0, 1)");
  positive(risk.cost.alpha, "risk.alpha");
  atLeast(risk.forecast_bias_window, 0, "risk.forecast_bias_window");
  atMost(risk.forecast_bias_window, kMaxForecastBiasWindow, "risk.forecast_bias_window");
  finite(risk.growth_forecast_floor, "risk.growth_forecast_floor");
  inRange(risk.growth_forecast_floor, 0.0, 1.0, false, "risk.growth_forecast_floor", "[0, 1]");
  finite(risk.stop_evidence, "risk.stop_evidence");
  inRange(risk.stop_evidence, 0.0, 1.0, false, "risk.stop_evidence", "[0, 1]");
  if (risk.alpha_plan) {
    positive(*risk.alpha_plan, "risk.alpha_plan");
    require(*risk.alpha_plan <= risk.cost.alpha, "risk.alpha_plan",
            "must not exceed risk.alpha = " + formatNumber(risk.cost.alpha) + ", got " +
                formatNumber(*risk.alpha_plan));
  }
  positive(risk.cost.gamma, "risk.gamma");
  positive(risk.sigma, "risk.sigma");
  if (risk.cautious) {
    // docs/math.md#cautious-mode: the guarantee rests on unexplored space being unsafe.
    require(risk.enabled, "risk.mode", "cautious mode needs risk.enabled: true");
    const double prior = priorRisk(scenario_);
    const double c = RiskMetric(risk.cost.metric, risk.cost.beta).coefficient();
    require(c > 0.0, "risk.mode",
            "cautious mode needs an upper-tail metric (var or cvar): with the expectation every "
            "point's risk is its mean, and unexplored space (mean 0) could never be unsafe");
    require(prior > risk.cost.alpha, "risk.mode",
            "cautious mode needs the prior risk of unexplored space above alpha, so that only "
            "what the robot has sensed counts as safe; r_beta of N(0, gp.signal_variance) = " +
                formatMeasure(prior) + " <= alpha = " + formatNumber(risk.cost.alpha) +
                ": raise gp.signal_variance above " +
                formatMeasure((risk.cost.alpha / c) * (risk.cost.alpha / c)) +
                " or use mode: optimistic");
    require(risk.check_whole_plan, "risk.check",
            "cautious mode checks the whole plan (it ends inside the certified set); "
            "remove check: execution");
    require(scenario_.planner.type != PlannerKind::kBitStar, "planner.type",
            "cautious mode plans with iGPMP2 (planner.type igpmp2 or hybrid), not bitstar");
  }
}

void Checker::checkPlanner() const {
  const Igpmp2Settings& igpmp2 = scenario_.planner.igpmp2;
  const std::string g = "planner.igpmp2.";
  atLeast(igpmp2.intervals, 1, g + "intervals");
  atMost(igpmp2.intervals, kMaxSupportStates, g + "intervals");
  positive(igpmp2.qc, g + "qc");
  positive(igpmp2.obstacle_sigma, g + "obstacle_sigma");
  nonNegative(igpmp2.obstacle_epsilon, g + "obstacle_epsilon");
  atLeast(igpmp2.interpolation_points, 0, g + "interpolation_points");
  positive(igpmp2.nonholonomic_sigma, g + "nonholonomic_sigma");
  positive(igpmp2.velocity_sigma, g + "velocity_sigma");
  atLeast(igpmp2.max_iterations, 1, g + "max_iterations");
  if (igpmp2.replan_budget_s) positive(*igpmp2.replan_budget_s, g + "replan_budget_s");
  require(igpmp2.linear_solver == ceres::DENSE_QR ||
              igpmp2.linear_solver == ceres::SPARSE_NORMAL_CHOLESKY,
          g + "linear_solver", "must be dense_qr or sparse_normal_cholesky");

  require(scenario_.planner.type != PlannerKind::kBitStar ||
              scenario_.robot.type == RobotType::kPoint,
          "planner.type",
          "BIT* plans for the point robot only (the robot is " +
              toString(scenario_.robot.type) + "); use igpmp2");
  const BitStarSettings& bitstar = scenario_.planner.bitstar;
  const std::string b = "planner.bitstar.";
  positive(bitstar.budget_s, b + "budget_s");
  atLeast(bitstar.max_iterations, 0, b + "max_iterations");
  positive(bitstar.edge_resolution, b + "edge_resolution");
  finite(bitstar.trigger_beta, b + "trigger_beta");
  // β′ < β: the trigger compares the new estimate against the old, more conservative bound.
  inRange(bitstar.trigger_beta, 0.0, scenario_.risk.cost.beta, true, b + "trigger_beta",
          "(0, risk.beta = " + formatNumber(scenario_.risk.cost.beta) + ")");
  atLeast(bitstar.samples_per_batch, 1, b + "samples_per_batch");

  const HybridSettings& hybrid = scenario_.planner.hybrid;
  const std::string h = "planner.hybrid.";
  atLeast(hybrid.candidates, 1, h + "candidates");
  atMost(hybrid.candidates, kMaxHybridCandidates, h + "candidates");
  positive(hybrid.resolution, h + "resolution");
  gridSize(scenario_.world.bounds, hybrid.resolution, h + "resolution");
  positive(hybrid.time_budget_s, h + "time_budget_s");
  nonNegative(hybrid.margin, h + "margin");
  atLeast(hybrid.period, 0, h + "period");
  require(hybrid.switch_ratio > 0.0 && hybrid.switch_ratio <= 1.0, h + "switch_ratio",
          "must be in (0, 1], got " + formatNumber(hybrid.switch_ratio));
}

void Checker::checkOutputsAndExpect() const {
  const ScenarioOutputs& outputs = scenario_.outputs;
  for (std::size_t i = 0; i < outputs.snapshot_steps.size(); ++i) {
    const std::string path = elementPath("outputs.snapshots", i);
    atLeast(outputs.snapshot_steps[i], 0, path);
    require(i == 0 || outputs.snapshot_steps[i] > outputs.snapshot_steps[i - 1], path,
            "snapshot steps must be increasing, got " + std::to_string(outputs.snapshot_steps[i]) +
                " after " + std::to_string(i > 0 ? outputs.snapshot_steps[i - 1] : 0));
  }
  atLeast(outputs.snapshot_count, 0, "outputs.snapshots");
  positive(outputs.field_resolution, "outputs.field_resolution");
  gridSize(scenario_.world.bounds, outputs.field_resolution, "outputs.field_resolution");
  nonNegative(scenario_.expect.max_hazard, "expect.max_hazard");
}

}  // namespace

void checkScenarioValues(const Scenario& scenario) { Checker(scenario).checkAll(); }

std::vector<std::string> scenarioWarnings(const Scenario& s) {
  std::vector<std::string> warnings;
  const RunEstimate e = estimateRun(s);
  auto warn = [&](bool slow, const std::string& path, const std::string& message) {
    if (slow) warnings.push_back(formatInputError(s.locate(path), path, "warning: " + message));
  };
  const bool bitstar = s.planner.type == PlannerKind::kBitStar;
  if (!bitstar) {
    const std::string g = "planner.igpmp2.";
    warn(e.residual_blocks > kWarnResidualBlocks, g + "interpolation_points",
         formatCount(e.residual_blocks) + " residual blocks per window; every replan will be slow");
    warn(e.sphere_checks > kWarnSphereChecks, "robot.spheres",
         formatCount(e.sphere_checks) + " sphere checks per window; every replan will be slow");
    warn(s.planner.igpmp2.max_iterations > kWarnIterations, g + "max_iterations",
         std::to_string(s.planner.igpmp2.max_iterations) +
             " Ceres iterations per replan may take long");
  }
  warn(s.robot.spheres.size() > kWarnSpheres, "robot.spheres",
       std::to_string(s.robot.spheres.size()) +
           " spheres; every collision check and obstacle factor scales with the count");
  if (bitstar) {
    const std::string b = "planner.bitstar.";
    warn(s.planner.bitstar.max_iterations == 0 && s.planner.bitstar.budget_s > kWarnBudgetS,
         b + "budget_s",
         "each (re)plan runs for " + formatNumber(s.planner.bitstar.budget_s) +
             " s with no iteration cap (planner.bitstar.max_iterations: 0), and BIT*'s memory "
             "grows with its batches");
    warn(s.planner.bitstar.samples_per_batch > kWarnSamplesPerBatch, b + "samples_per_batch",
         std::to_string(s.planner.bitstar.samples_per_batch) + " samples per batch will be slow");
    warn(e.edge_samples > kWarnEdgeSamples, b + "edge_resolution",
         formatCount(e.edge_samples) + " risk samples per long edge will be slow");
  }
  warn(e.gp_samples > kWarnGpSamples, s.sensor.spacing > 0.0 ? "sensor.spacing" : "duration",
       "about " + formatCount(e.gp_samples) +
           " GP samples; each GP update and risk query grows with the square of the count");
  warn(e.field_cells * e.steps > kWarnFieldCellSteps, "outputs.field_resolution",
       formatCount(e.field_cells * e.steps) + " belief field cells written (cells · steps)");
  if (s.risk.enabled) {
    // What the belief says about every place not yet sensed.
    const double prior = priorRisk(s);
    const double alpha = s.risk.cost.alpha;
    const double noise = std::sqrt(s.sensor.noise_variance);
    warn(prior > alpha && !s.risk.cautious, "gp.signal_variance",
         "the prior risk of unexplored space (r_beta of N(0, signal_variance) = " +
             formatMeasure(prior) + ") is above alpha = " + formatNumber(alpha) +
             ": every place the robot has not sensed counts as unsafe, so it may not move");
    warn(prior <= alpha && prior >= alpha - noise, "gp.signal_variance",
         "the prior risk of unexplored space (r_beta of N(0, signal_variance) = " +
             formatMeasure(prior) + ") is within one sensor noise sigma (" + formatMeasure(noise) +
             ") under alpha = " + formatNumber(alpha) +
             ": the robot trusts unexplored space and learns of a hazard only on its slope");
  }
  warn(s.risk.cautious && s.gp.fit_period > 0, "gp.fit_period",
       "cautious mode's guarantee assumes the GP hyperparameters are known; refitting them "
       "from the samples (fit_period > 0) voids it");
  warn(s.risk.cost.beta < kWarnBeta, "risk.beta",
       formatNumber(s.risk.cost.beta) + " is far in the tail; the risk is ill-conditioned and "
       "planning may be slow (0.05 is the 95 % level)");
  return warnings;
}

std::vector<std::string> scenarioExplanation(const Scenario& s) {
  std::vector<std::string> lines;
  const Eigen::Vector2d extent = s.world.bounds.max - s.world.bounds.min;
  const double cells_x = cellsToCover(extent.x(), s.world.resolution);
  const double cells_y = cellsToCover(extent.y(), s.world.resolution);
  lines.push_back("world: " + formatPoint(s.world.bounds.min) + " to " +
                  formatPoint(s.world.bounds.max) + " m; " +
                  (s.map.map_server.empty()
                       ? std::to_string(s.map.obstacles.circles.size() +
                                        s.map.obstacles.rectangles.size() +
                                        s.map.obstacles.polygons.size()) +
                             " obstacle primitive(s) rasterised on a " + formatCount(cells_x) +
                             " x " + formatCount(cells_y) + " grid at " +
                             formatNumber(s.world.resolution) + " m"
                       : "map_server map " + s.map.map_server + " (" +
                             std::to_string(s.map.grid.width()) + " x " +
                             std::to_string(s.map.grid.height()) + " cells)"));
  lines.push_back("robot: " + toString(s.robot.type) + ", start " + formatPoint(s.start.position) +
                  ", goal " + formatPoint(s.goal.position) + ", straight line " +
                  formatMeasure((s.goal.position - s.start.position).norm()) + " m");
  lines.push_back("hazard: " + std::to_string(s.hazard_sources.size()) + " source(s)");
  for (std::size_t i = 0; i < s.hazard_sources.size(); ++i) {
    const HazardSource& h = s.hazard_sources[i];
    lines.push_back("  hazard.sources[" + std::to_string(i) + "]: peak " + formatNumber(h.gain) +
                    " at " + formatPoint(h.peak()) + " (centre " + formatPoint(h.centre) +
                    " moved " + formatNumber(h.orbit_radius) + " m by orbit_radius at phase " +
                    formatNumber(h.phase) + "), widths " + formatNumber(h.width_x) + " x " +
                    formatNumber(h.width_y) + " m");
  }
  const double prior = priorRisk(s);
  const double alpha = s.risk.cost.alpha;
  lines.push_back(
      "risk: alpha " + formatNumber(alpha) + "; prior risk of unexplored space (r_beta of N(0, " +
      formatNumber(s.gp.hyperparameters.signal_variance) + ")) " + formatMeasure(prior) +
      (prior > alpha ? ", above alpha: unexplored space counts as unsafe"
                     : ", " + formatMeasure(alpha - prior) + " under alpha: unexplored space "
                                                             "counts as safe until sensed") +
      (s.risk.cautious ? "; mode cautious: the robot plans only inside the set it has certified "
                         "(r_beta <= alpha - " + formatMeasure(cautiousMargin(s)) + ")"
                       : "; mode optimistic"));
  const RunEstimate e = estimateRun(s);
  lines.push_back("run: " + formatCount(e.steps) + " planning steps over " +
                  formatMeasure(e.mission_time_s) + " s and about " + formatCount(e.gp_samples) +
                  " GP samples along the straight line (sensor.spacing " +
                  formatNumber(s.sensor.spacing) + " m); a detour adds steps and samples");
  return lines;
}

}  // namespace riskplan
