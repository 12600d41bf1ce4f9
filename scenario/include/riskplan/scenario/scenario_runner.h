#pragma once
// A scenario file end to end: the world, robot, hazard, GP belief and the planner it names,
// run through the closed-loop episode, optionally written as a run directory.

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "riskplan/scenario/scenario.h"
#include "riskplan/optim/trajectory_optimizer.h"
#include "riskplan/sim/episode.h"
#include "riskplan/optim/online_planner.h"

namespace riskplan {

class CostTerm;  // riskplan/optim/cost_term.h

// Everything an episode of a scenario needs, built once (world, GP, risk cost, planner).
struct ScenarioSetup {
  std::shared_ptr<const World> world;
  RobotModel robot;
  HazardField hazard;
  std::shared_ptr<GaussianProcess> gp;  // the planner's belief, filled by the episode
  std::shared_ptr<const RiskCost> risk;  // r_β on that GP with α (records and the plan check)
  // The planners' cost on the same GP, its knee at risk.alpha_plan.
  std::shared_ptr<const RiskCost> planning_risk;
  std::unique_ptr<OnlinePlanner> planner;
  std::shared_ptr<const PlanCheck> check;  // the safety supervisor's plan check
  RobotState start;
  EpisodeSettings episode;
};

struct ScenarioOverrides {
  std::optional<bool> risk_enabled;  // e.g. false: the same scenario, risk-unaware
  // User-defined cost terms added to every iGPMP2 window (OptimizerSettings::user_terms).
  // setupScenario throws std::invalid_argument for a null entry, or for a non-empty list with
  // the bitstar planner, which has no Ceres problem to add them to.
  std::vector<std::shared_ptr<const CostTerm>> user_terms;
  // OptimizerSettings::batch_risk_evaluations of the iGPMP2 step (default on); off runs each
  // risk factor alone, for the comparison in bench_igpmp2_planner and its test.
  std::optional<bool> batch_risk_evaluations;
  // The scenario's world when the caller already built it (buildWorld(scenario), e.g. to
  // validate the start and goal): setupScenario then uses it instead of building it again.
  std::shared_ptr<const World> world;
};

// The scenario's planner.igpmp2, duration, risk.sigma and robot.max_speed as optimiser settings
// (use_risk true, no user terms): the one mapping the iGPMP2 planner and the campaign's oracle
// share.
OptimizerSettings optimizerSettings(const Scenario& scenario, int configuration_dim);

// The plan check of a scenario (α, spacing ℓ/5, robot limits) on the given belief.
PlanCheckSettings planCheckSettings(const Scenario& scenario);

// robot.nominal_speed, else robot.max_speed, else the straight start–goal distance / duration.
double nominalSpeed(const Scenario& scenario);
// risk.alpha_plan, else α − max(0.1 g, min(3δ, g − δ)), g = α − priorRisk, δ =
// executionMargin (α when the prior is above α): three execution margins below α where the gap
// allows it but at least one margin above the prior, and always at least a tenth of the gap
// below α.
double alphaPlan(const Scenario& scenario);

// Loads nothing: takes a checked scenario (loadScenario + validateScenario) and builds its run.
ScenarioSetup setupScenario(const Scenario& scenario, const ScenarioOverrides& overrides = {});

// Runs the episode of a scenario; progress is called after every step.
EpisodeResult runScenario(const Scenario& scenario, const ScenarioOverrides& overrides = {},
                          const EpisodeProgress& progress = {});

struct ReplayOptions {
  std::string out_dir;        // written as apps/plot_run.py reads it
  ScenarioOverrides overrides;
  // Per-step progress line to this stream (nullptr: silent).
  std::function<void(const std::string&)> progress;
  // run.json then says "drawing figures"; the caller marks it complete (markRunComplete).
  bool figures_to_follow = false;
};

// runScenario plus the run directory (fields, CSVs, run.json, metrics.json, timing.json). The
// directory must not exist or be empty; the CLI asks for --force before clearing one.
EpisodeResult replayScenario(const Scenario& scenario, const ReplayOptions& options);

}  // namespace riskplan
