#pragma once
// One closed-loop episode (the paper's Algorithms 1 and 2 share this loop): sample the hazard
// at the start, plan, then repeatedly move along the plan, sample the true hazard with noise,
// add the samples to the GP and let the planner replan, until the plan's end or a step limit.

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "riskplan/core/hazard_field.h"
#include "riskplan/core/robot_model.h"
#include "riskplan/core/world.h"
#include "riskplan/gp/gaussian_process.h"
#include "riskplan/gp/risk_cost.h"
#include "riskplan/sim/online_planner.h"
#include "riskplan/sim/robot_simulator.h"

namespace riskplan {

struct EpisodeSettings {
  Eigen::Vector2d goal = Eigen::Vector2d::Zero();
  double goal_tolerance_m = 0.25;
  // Distance between hazard samples along the executed path, m; 0 = one sample at the end of
  // every move (at each support state, as in Algorithm 2).
  double sample_spacing_m = 0.0;
  double sensor_noise_variance = 0.5;
  std::uint64_t seed = 0;
  int gp_fit_period = 0;       // refit hyperparameters every k samples (0 = never)
  int max_steps = 1000;        // safety stop
  SimulatorSettings simulator;
  double density_m = 0.02;     // spacing of the dense executed path used by the metrics
};

struct HazardSample {
  int step = 0;  // the move after which the sample was taken (0 = the start sample)
  Eigen::Vector2d position = Eigen::Vector2d::Zero();
  double value = 0.0;  // noisy reading z
};

struct StepRecord {
  int step = 0;
  RobotState state;              // where the robot is when this plan is made
  PlanUpdate update;             // the plan it then follows
  std::size_t num_samples = 0;   // GP samples at planning time
  double true_hazard = 0.0;      // g at the robot
  double max_plan_risk = 0.0;    // max r_β(ĝ) along the remaining plan under the current GP
  double tracking_error_m = 0.0; // |executed − planned position| at the end of the previous move
};

struct EpisodeMetrics {
  bool goal_reached = false;
  bool collision_free = false;        // dense check of the executed path
  double min_clearance_m = 0.0;
  double max_true_hazard = 0.0;        // max g along the executed path
  double integrated_true_hazard = 0.0; // ∫ g ds along the executed path
  double length_above_alpha_m = 0.0;   // length of executed path with g > α
  double path_length_m = 0.0;
  double time_to_goal_s = 0.0;         // time of the final state (−1 if not reached)
  double planning_time_median_ms = 0.0;
  double planning_time_p95_ms = 0.0;
  double planning_time_max_ms = 0.0;
  int steps = 0;
  int replans = 0;
  int failed_replans = 0;
  int triggers = 0;
  double max_tracking_error_m = 0.0;
  std::size_t num_samples = 0;
  double final_goal_distance_m = 0.0;
};

struct EpisodeResult {
  std::vector<StepRecord> steps;
  std::vector<RobotState> executed;  // every simulated state, start included
  std::vector<HazardSample> samples;
  EpisodeMetrics metrics;
};

// Called after each step with (step index, record) so the CLI can show progress.
using EpisodeProgress = std::function<void(const StepRecord&)>;

// The GP is the planner's belief: the planner was built with a RiskCost on the same GP, so
// the samples added here are what it sees at its next replan. risk_for_metrics evaluates
// r_β along plans for the records whether or not the planner uses it.
EpisodeResult runEpisode(const World& world, const RobotModel& robot, const HazardField& hazard,
                         const RobotState& start, const EpisodeSettings& settings,
                         const std::shared_ptr<GaussianProcess>& gp,
                         const RiskCost& risk_for_metrics, double alpha, OnlinePlanner& planner,
                         const EpisodeProgress& progress = {});

// The fraction-quantile (0.5 = median) of values, interpolating linearly between order
// statistics at rank (n − 1)·fraction; if_empty when there are no values.
double percentile(std::vector<double> values, double fraction, double if_empty = 0.0);

// Metrics of an executed path (dense states) against the truth; exposed for tests and for
// baselines that do not run the loop.
EpisodeMetrics measureExecutedPath(const World& world, const RobotModel& robot,
                                   const HazardField& hazard, double alpha,
                                   const std::vector<RobotState>& executed, double density_m);

}  // namespace riskplan
