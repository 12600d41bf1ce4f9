#include "riskplan/sim/scenario_runner.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "riskplan/optim/bitstar_planner.h"
#include "riskplan/optim/incremental_planner.h"
#include "riskplan/sim/run_output.h"

namespace riskplan {

namespace {

bool riskEnabled(const Scenario& scenario, const ScenarioOverrides& overrides) {
  return overrides.risk_enabled.value_or(scenario.risk.enabled);
}

std::unique_ptr<OnlinePlanner> makeIgpmp2(const Scenario& s, const ScenarioSetup& setup,
                                          bool use_risk, const ScenarioOverrides& overrides) {
  IncrementalPlannerSettings settings;
  settings.optimizer = optimizerSettings(s, setup.robot.configurationDim());
  settings.optimizer.use_risk = use_risk;
  settings.optimizer.user_terms = overrides.user_terms;
  return std::make_unique<IncrementalGpmp2Planner>(
      setup.world, setup.robot, settings, use_risk ? setup.risk : nullptr,
      toConfiguration(s.goal, setup.robot.type()));
}

std::unique_ptr<OnlinePlanner> makeBitStar(const Scenario& s, const ScenarioSetup& setup,
                                           bool use_risk) {
  const BitStarSettings& p = s.planner.bitstar;
  BitStarPlannerSettings settings;
  settings.budget_s = p.budget_s;
  settings.max_iterations = p.max_iterations;
  settings.integral.resolution_m = p.edge_resolution;
  settings.trigger_beta = p.trigger_beta;
  settings.samples_per_batch = static_cast<unsigned int>(p.samples_per_batch);
  settings.sampler.seed = static_cast<std::uint32_t>(s.seed & 0xffffffffu) + 1u;
  settings.objective = use_risk ? BitStarObjective::kRiskLineIntegral : BitStarObjective::kPathLength;
  settings.event_trigger = use_risk;
  // The scenario's duration is what the iGPMP2 run takes for the straight line; BIT* moves at
  // the robot's speed limit, or at the straight line's speed over that duration.
  const double straight = (s.goal.position - s.start.position).norm();
  settings.speed_mps = s.robot.max_speed_mps.value_or(std::max(0.1, straight / s.duration_s));
  if (s.sensor.spacing > 0.0) settings.step_distance_m = s.sensor.spacing;
  return std::make_unique<BitStarPlanner>(*setup.world, setup.robot, *setup.risk,
                                          s.goal.position, settings);
}

std::vector<int> snapshotSteps(const Scenario& s, int last_step) {
  if (!s.outputs.snapshot_steps.empty()) return s.outputs.snapshot_steps;
  std::vector<int> steps;
  const int count = s.outputs.snapshot_count;
  for (int c = 1; c <= count; ++c) {
    const int step = static_cast<int>(std::lround(static_cast<double>(c) * last_step / (count + 1)));
    if (step > 0 && step < last_step && (steps.empty() || step > steps.back())) steps.push_back(step);
  }
  return steps;
}

std::string progressLine(const StepRecord& r, const Scenario& s, int planned_steps) {
  char buffer[256];
  const char* status = !r.update.plan_usable ? "  PLAN UNUSABLE"
                       : !r.update.note.empty() ? "  kept last plan"
                       : r.update.triggered    ? "  replanning triggered"
                                               : "";
  if (planned_steps > 0) {
    std::snprintf(buffer, sizeof(buffer),
                  "step %3d/%d  t=%6.2f s  samples=%4zu  g=%7.2f  max plan risk=%7.2f (alpha %g)"
                  "  plan %6.1f ms%s",
                  r.step, planned_steps, r.state.t, r.num_samples, r.true_hazard, r.max_plan_risk,
                  s.risk.cost.alpha, 1e3 * r.update.planning_time_s, status);
  } else {
    std::snprintf(buffer, sizeof(buffer),
                  "step %3d  t=%6.2f s  samples=%4zu  g=%7.2f  max plan risk=%7.2f (alpha %g)"
                  "  plan %6.1f ms%s",
                  r.step, r.state.t, r.num_samples, r.true_hazard, r.max_plan_risk,
                  s.risk.cost.alpha, 1e3 * r.update.planning_time_s, status);
  }
  std::string line = buffer;
  if (!r.update.note.empty()) line += " (" + r.update.note + ")";
  return line;
}

}  // namespace

OptimizerSettings optimizerSettings(const Scenario& s, int configuration_dim) {
  const Igpmp2Settings& p = s.planner.igpmp2;
  OptimizerSettings o;
  o.num_intervals = p.support_states;
  o.total_time_s = s.duration_s;
  o.qc = p.qc * Eigen::MatrixXd::Identity(configuration_dim, configuration_dim);
  o.obstacle_sigma = p.obstacle_sigma;
  o.obstacle_epsilon_m = p.obstacle_epsilon;
  o.interpolation_points = p.interpolation_points;
  o.use_risk = true;
  o.risk_sigma = s.risk.sigma;
  o.nonholonomic_sigma = p.nonholonomic_sigma;
  o.max_speed_mps = s.robot.max_speed_mps;
  o.speed_sigma = p.velocity_sigma;
  o.linear_solver = p.linear_solver;
  o.max_iterations = p.max_iterations;
  return o;
}

ScenarioSetup setupScenario(const Scenario& scenario, const ScenarioOverrides& overrides) {
  ScenarioSetup setup{std::make_shared<const World>(buildWorld(scenario)), buildRobot(scenario),
                      HazardField(scenario.hazard_sources), nullptr, nullptr, nullptr, {}, {}};
  setup.gp = std::make_shared<GaussianProcess>(scenario.gp.hyperparameters);
  setup.risk = std::make_shared<const RiskCost>(setup.gp, scenario.risk.cost);

  const RobotType type = setup.robot.type();
  setup.start.t = 0.0;
  setup.start.q = toConfiguration(scenario.start, type);
  setup.start.q_dot = Eigen::VectorXd::Zero(setup.robot.configurationDim());

  const bool use_risk = riskEnabled(scenario, overrides);
  if (!overrides.user_terms.empty() && scenario.planner.type != PlannerKind::kIgpmp2) {
    throw std::invalid_argument("ScenarioOverrides.user_terms: scenario '" + scenario.name +
                                "' uses the bitstar planner, which has no Ceres problem; user "
                                "cost terms need planner.type igpmp2");
  }
  setup.planner = scenario.planner.type == PlannerKind::kIgpmp2
                      ? makeIgpmp2(scenario, setup, use_risk, overrides)
                      : makeBitStar(scenario, setup, use_risk);

  EpisodeSettings& e = setup.episode;
  e.goal = scenario.goal.position;
  e.goal_tolerance_m = scenario.goal_tolerance;
  e.sample_spacing_m = scenario.sensor.spacing;
  e.sensor_noise_variance = scenario.sensor.noise_variance;
  e.seed = scenario.seed;
  e.gp_fit_period = scenario.gp.fit_period;
  // The speed limit is a hard actuator limit in simulation and a soft hinge in the planner.
  if (scenario.robot.max_speed_mps) e.simulator.max_speed = *scenario.robot.max_speed_mps;
  e.max_steps = scenario.planner.type == PlannerKind::kIgpmp2
                    ? scenario.planner.igpmp2.support_states
                    : 2000;
  return setup;
}

EpisodeResult runScenario(const Scenario& scenario, const ScenarioOverrides& overrides,
                          const EpisodeProgress& progress) {
  ScenarioSetup setup = setupScenario(scenario, overrides);
  return runEpisode(*setup.world, setup.robot, setup.hazard, setup.start, setup.episode, setup.gp,
                    *setup.risk, scenario.risk.cost.alpha, *setup.planner, progress);
}

EpisodeResult replayScenario(const Scenario& scenario, const ReplayOptions& options) {
  ScenarioSetup setup = setupScenario(scenario, options.overrides);
  RunDescription description;
  description.scenario_name = scenario.name;
  description.planner = setup.planner->name();
  description.robot = toString(setup.robot.type());
  description.alpha = scenario.risk.cost.alpha;
  const RiskMetricKind metric = scenario.risk.cost.metric;
  description.risk_metric = metric == RiskMetricKind::kExpectation ? "mean" : toString(metric);
  description.beta = scenario.risk.cost.beta;
  description.bounds = setup.world->bounds;
  description.robot_radius = setup.robot.boundingRadius();
  description.start = setup.start.q;
  description.goal = toConfiguration(scenario.goal, setup.robot.type());
  description.animation = scenario.outputs.animation;
  description.field_resolution = scenario.outputs.field_resolution;
  description.figures_to_follow = options.figures_to_follow;
  RunRecorder recorder(options.out_dir, description, *setup.world, setup.hazard);

  const int planned_steps = scenario.planner.type == PlannerKind::kIgpmp2
                                ? scenario.planner.igpmp2.support_states
                                : 0;
  EpisodeResult result = runEpisode(
      *setup.world, setup.robot, setup.hazard, setup.start, setup.episode, setup.gp, *setup.risk,
      scenario.risk.cost.alpha, *setup.planner, [&](const StepRecord& record) {
        recorder.recordStep(record, *setup.risk);
        if (options.progress) options.progress(progressLine(record, scenario, planned_steps));
      });
  recorder.setSnapshotSteps(snapshotSteps(scenario, result.steps.empty() ? 0 : result.steps.back().step));
  recorder.finish(result);
  return result;
}

}  // namespace riskplan
