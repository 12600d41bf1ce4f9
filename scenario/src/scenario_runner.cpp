#include "riskplan/scenario/scenario_runner.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "riskplan/optim/bitstar_planner.h"
#include "riskplan/optim/cautious_planner.h"
#include "riskplan/optim/hybrid_planner.h"
#include "riskplan/optim/igpmp2_planner.h"
#include "riskplan/sim/run_output.h"

namespace riskplan {

namespace {

bool riskEnabled(const Scenario& scenario, const ScenarioOverrides& overrides) {
  return overrides.risk_enabled.value_or(scenario.risk.enabled);
}

// The iGPMP2 replanning step's settings, shared by the igpmp2 and hybrid planners.
IncrementalPlannerSettings igpmp2Settings(const Scenario& s, const ScenarioSetup& setup,
                                          bool use_risk, const ScenarioOverrides& overrides) {
  IncrementalPlannerSettings settings;
  settings.optimizer = optimizerSettings(s, setup.robot.configurationDim());
  settings.optimizer.use_risk = use_risk;
  settings.optimizer.user_terms = overrides.user_terms;
  if (overrides.batch_risk_evaluations) {
    settings.optimizer.batch_risk_evaluations = *overrides.batch_risk_evaluations;
  }
  settings.nominal_speed_mps = nominalSpeed(s);
  if (s.planner.igpmp2.replan_budget_s) settings.replan_budget_s = *s.planner.igpmp2.replan_budget_s;
  return settings;
}

std::unique_ptr<OnlinePlanner> makeIgpmp2(const Scenario& s, const ScenarioSetup& setup,
                                          bool use_risk, const ScenarioOverrides& overrides) {
  return std::make_unique<IncrementalGpmp2Planner>(
      setup.world, setup.robot, igpmp2Settings(s, setup, use_risk, overrides),
      use_risk ? setup.planning_risk : nullptr, toConfiguration(s.goal, setup.robot.type()));
}

std::unique_ptr<OnlinePlanner> makeHybrid(const Scenario& s, const ScenarioSetup& setup,
                                          const ScenarioOverrides& overrides) {
  HybridPlannerSettings settings;
  settings.local = igpmp2Settings(s, setup, true, overrides);
  const HybridSettings& h = s.planner.hybrid;
  settings.search.max_candidates = h.candidates;
  settings.search.resolution_m = h.resolution;
  settings.search.time_budget_s = h.time_budget_s;
  settings.margin_threshold = h.margin;
  settings.period_steps = h.period;
  settings.switch_ratio = h.switch_ratio;
  return std::make_unique<HybridPlanner>(setup.world, setup.robot, settings, setup.planning_risk,
                                         toConfiguration(s.goal, setup.robot.type()), setup.check);
}

// Cautious mode (docs/math.md#cautious-mode): iGPMP2 plans to the certified set's frontier.
std::unique_ptr<OnlinePlanner> makeCautious(const Scenario& s, const ScenarioSetup& setup,
                                            const ScenarioOverrides& overrides) {
  CautiousPlannerSettings settings;
  settings.local = igpmp2Settings(s, setup, true, overrides);
  settings.set.resolution_m = cautiousResolution(s);
  settings.set.margin = cautiousMargin(s);
  settings.goal_turn_radius_m = 0.5 * s.goal_tolerance;
  return std::make_unique<CautiousPlanner>(setup.world, setup.robot, settings, setup.planning_risk,
                                           toConfiguration(s.goal, setup.robot.type()), setup.check);
}

std::unique_ptr<OnlinePlanner> makeBitStar(const Scenario& s, const ScenarioSetup& setup,
                                           bool use_risk) {
  const BitStarSettings& p = s.planner.bitstar;
  BitStarPlannerSettings settings;
  settings.budget_s = p.budget_s;
  settings.max_iterations = p.max_iterations;
  settings.integral.resolution_m = p.edge_resolution;
  if (use_risk) settings.integral.forbidden_above = s.risk.cost.alpha;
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
  return std::make_unique<BitStarPlanner>(*setup.world, setup.robot, *setup.planning_risk,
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
  std::string status_text = std::string("  ") + toString(r.status);
  if (r.rejected_by != PlanTest::kNone) {
    status_text += std::string(" (proposal rejected: ") + toString(r.rejected_by) + ")";
  }
  if (r.update.replan_trigger) status_text += "  replanning triggered";
  const char* status = status_text.c_str();
  if (planned_steps > 0) {
    std::snprintf(buffer, sizeof(buffer),
                  "step %3d (planned %d)  t=%6.2f s  samples=%4zu  g=%7.2f  max plan risk=%7.2f (alpha %g)"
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
  if (followsPlan(r.status)) {
    char risk[64];
    std::snprintf(risk, sizeof(risk), "  executed-span risk %.2f", r.executed_plan_risk);
    line += risk;
  }
  return line;
}

}  // namespace

OptimizerSettings optimizerSettings(const Scenario& s, int configuration_dim) {
  const Igpmp2Settings& p = s.planner.igpmp2;
  OptimizerSettings o;
  o.num_intervals = p.intervals;
  o.total_time_s = s.duration_s;
  o.qc = p.qc * Eigen::MatrixXd::Identity(configuration_dim, configuration_dim);
  o.obstacle_sigma = p.obstacle_sigma;
  o.obstacle_epsilon_m = p.obstacle_epsilon;
  o.interpolation_points = p.interpolation_points;
  o.use_risk = true;
  o.risk_sigma = s.risk.sigma;
  o.nonholonomic_sigma = p.nonholonomic_sigma;
  // The speed hinge at max_speed, else (optimistic mode) at the nominal speed: without it a
  // plan making up for lost time ran a car into a steep flank at 1.3× its nominal speed, and
  // the supervisor's stops and slow-downs cost more time than the rush won (docs/results.md).
  // Cautious mode moves inside its certified set at the pace its own planner sets.
  o.max_speed_mps = s.robot.max_speed_mps;
  if (!o.max_speed_mps && !s.risk.cautious) o.max_speed_mps = nominalSpeed(s);
  o.speed_sigma = p.velocity_sigma;
  if (configuration_dim == 3) o.max_turn_rate_radps = s.robot.max_turn_rate_radps;
  o.linear_solver = p.linear_solver;
  o.max_iterations = p.max_iterations;
  return o;
}

double nominalSpeed(const Scenario& s) {
  if (s.robot.nominal_speed_mps) return *s.robot.nominal_speed_mps;
  if (s.robot.max_speed_mps) return *s.robot.max_speed_mps;
  return std::max(0.1, (s.goal.position - s.start.position).norm() / s.duration_s);
}

double alphaPlan(const Scenario& s) {
  if (s.risk.alpha_plan) return *s.risk.alpha_plan;
  // The knee sits below α by max(0.1 g, min(3δ, g − δ)), g = α − prior risk, δ the execution
  // margin (docs/math.md#plan-check, "Planning threshold"): a knee within δ of α plans along
  // the contour the plan check refuses to execute on (α − δ), so it goes three margins down
  // where the gap allows; but it stays a margin above the prior, since a knee below the prior
  // makes all unexplored space cost alike (f > 1, zero gradient) and pulls every plan back onto
  // explored ground. A prior within δ of α leaves no room: a tenth of the gap.
  const double alpha = s.risk.cost.alpha;
  const double gap = alpha - priorRisk(s);
  if (!(gap > 0.0)) return alpha;
  const double delta = executionMargin(s);
  const double margin = std::max(kAlphaPlanMarginFraction * gap,
                                 std::min(kAlphaPlanExecutionMargins * delta, gap - delta));
  return alpha - margin;
}

PlanCheckSettings planCheckSettings(const Scenario& s) {
  PlanCheckSettings c;
  c.alpha = s.risk.cost.alpha;
  // A fifth of the GP length scale: r_β cannot change much between two checked points.
  c.risk_spacing_m = 0.2 * s.gp.hyperparameters.length_scale;
  c.risk_whole_plan = s.risk.check_whole_plan;
  c.max_speed_mps = s.robot.max_speed_mps;
  c.max_turn_rate_radps = s.robot.max_turn_rate_radps;
  c.brake_deceleration_mps2 = s.robot.max_deceleration_mps2;
  c.forecast_lag_m = s.sensor.spacing;  // 0: the reading is taken where the robot plans
  c.forecast_bias_window = s.risk.forecast_bias_window;
  c.growth_forecast_floor = s.risk.growth_forecast_floor;
  c.stop_evidence = s.risk.stop_evidence;
  // Cautious mode plans inside its certified set, which has its own margin (cautiousMargin).
  c.execution_margin = s.risk.cautious ? 0.0 : executionMargin(s);
  // The closed loop's safety monitor re-checks at every reading (SupervisorSettings), except in
  // cautious mode, which runs without it (setupScenario).
  c.reaction_distance_m = s.risk.cautious ? 0.0 : s.sensor.spacing;
  return c;
}

ScenarioSetup setupScenario(const Scenario& scenario, const ScenarioOverrides& overrides) {
  ScenarioSetup setup{overrides.world ? overrides.world
                                      : std::make_shared<const World>(buildWorld(scenario)),
                      buildRobot(scenario),
                      HazardField(scenario.hazard_sources, scenario.hazard_prior_sample),
                      nullptr, nullptr, nullptr, nullptr, nullptr, {}, {}};
  setup.gp = std::make_shared<GaussianProcess>(scenario.gp.hyperparameters);
  setup.risk = std::make_shared<const RiskCost>(setup.gp, scenario.risk.cost);
  RiskCostParameters planning = scenario.risk.cost;
  planning.alpha = alphaPlan(scenario);
  setup.planning_risk = std::make_shared<const RiskCost>(setup.gp, planning);

  const RobotType type = setup.robot.type();
  setup.start.t = 0.0;
  setup.start.q = toConfiguration(scenario.start, type);
  setup.start.q_dot = Eigen::VectorXd::Zero(setup.robot.configurationDim());

  const bool use_risk = riskEnabled(scenario, overrides);
  if (!overrides.user_terms.empty() && !usesIgpmp2(scenario.planner.type)) {
    throw std::invalid_argument("ScenarioOverrides.user_terms: scenario '" + scenario.name +
                                "' uses the bitstar planner, which has no Ceres problem; user "
                                "cost terms need planner.type igpmp2");
  }
  EpisodeSettings& e = setup.episode;
  e.goal = scenario.goal.position;
  e.goal_tolerance_m = scenario.goal_tolerance;
  e.sample_spacing_m = scenario.sensor.spacing;
  e.sensor_noise_variance = scenario.sensor.noise_variance;
  e.seed = scenario.seed;
  e.gp_fit_period = scenario.gp.fit_period;
  // The speed limit is a hard actuator limit in simulation and a soft hinge in the planner.
  if (scenario.robot.max_speed_mps) e.simulator.max_speed = *scenario.robot.max_speed_mps;
  e.goal_heading_rad = scenario.goal.heading_rad;
  e.goal_heading_tolerance_rad = scenario.goal_heading_tolerance;
  e.mission_time_limit_s = scenario.mission_time_limit_s.value_or(3.0 * scenario.duration_s);
  e.supervisor.decision_period_s =
      usesIgpmp2(scenario.planner.type)
          ? scenario.duration_s / scenario.planner.igpmp2.intervals
          : (scenario.sensor.spacing > 0.0 ? scenario.sensor.spacing : 0.1) / nominalSpeed(scenario);
  e.supervisor.retreat_speed_mps = 0.5 * nominalSpeed(scenario);
  e.supervisor.retreat_step_m = e.supervisor.retreat_speed_mps * e.supervisor.decision_period_s;
  e.supervisor.max_retreat_m = 4.0 * scenario.gp.hyperparameters.length_scale;
  e.supervisor.feasibility_resolution_m = 0.25 * scenario.gp.hyperparameters.length_scale;
  // Every decision takes at least one decision period; twice that many bounds the loop.
  e.max_steps = 2 * static_cast<int>(std::ceil(e.mission_time_limit_s / e.supervisor.decision_period_s)) + 10;
  setup.check = std::make_shared<const PlanCheck>(setup.world, setup.robot,
                                                  planCheckSettings(scenario),
                                                  use_risk ? setup.risk : nullptr);
  if (scenario.risk.cautious && use_risk && usesIgpmp2(scenario.planner.type)) {
    e.supervisor.explore_belief = false;  // the planner explores its certified set itself
    // Its plans end at rest inside the certified set, each its own stop; a mid-move brake along
    // one climbs where the next plan would turn away (measured: source_on_line_cautious 23.1 ->
    // 32.1 with the monitor, docs/results.md).
    e.supervisor.safety_monitor = false;
    setup.planner = makeCautious(scenario, setup, overrides);
    return setup;
  }
  switch (scenario.planner.type) {
    case PlannerKind::kIgpmp2:
      setup.planner = makeIgpmp2(scenario, setup, use_risk, overrides);
      break;
    case PlannerKind::kBitStar:
      setup.planner = makeBitStar(scenario, setup, use_risk);
      break;
    case PlannerKind::kHybrid:
      // The global search is over the risk cost: without risk, hybrid is iGPMP2.
      setup.planner = use_risk ? makeHybrid(scenario, setup, overrides)
                               : makeIgpmp2(scenario, setup, false, overrides);
      break;
  }
  return setup;
}

EpisodeResult runScenario(const Scenario& scenario, const ScenarioOverrides& overrides,
                          const EpisodeProgress& progress) {
  ScenarioSetup setup = setupScenario(scenario, overrides);
  return runEpisode(*setup.world, setup.robot, setup.hazard, setup.start, setup.episode, setup.gp,
                    *setup.risk, scenario.risk.cost.alpha, *setup.planner, *setup.check, progress);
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

  const int planned_steps = usesIgpmp2(scenario.planner.type)
                                ? scenario.planner.igpmp2.intervals
                                : 0;
  EpisodeResult result = runEpisode(
      *setup.world, setup.robot, setup.hazard, setup.start, setup.episode, setup.gp, *setup.risk,
      scenario.risk.cost.alpha, *setup.planner, *setup.check, [&](const StepRecord& record) {
        recorder.recordStep(record, *setup.risk);
        if (options.progress) options.progress(progressLine(record, scenario, planned_steps));
      });
  recorder.setSnapshotSteps(snapshotSteps(scenario, result.steps.empty() ? 0 : result.steps.back().step));
  recorder.finish(result);
  return result;
}

}  // namespace riskplan
