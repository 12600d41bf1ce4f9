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
#include "riskplan/optim/online_planner.h"
#include "riskplan/optim/plan_check.h"
#include "riskplan/sim/robot_simulator.h"

namespace riskplan {

// The safety supervisor between the planner and the robot (docs/architecture.md, "Safety
// supervisor"): the robot executes only plans that passed the PlanCheck. When a proposal is
// refused it asks the planner to repair (re-solve from other initialisations); failing that
// it brakes to rest along the plan it was following and holds, sensing and asking for
// repairs, for hold_decisions decisions; then it retreats along the executed path (which the
// robot's own samples certify) in steps of retreat_step_m, asking for a repair after each,
// up to max_retreat_m; when the retreat is exhausted it follows the belief's own route to the
// goal (a grid search on {r_β ≤ α} ∩ free space, optimised by the planner) if that plan passes
// the check; and it ends the mission with the infeasible verdict when the belief admits no
// path to the goal under α or the retreat is exhausted and no route's plan passes.
struct SupervisorSettings {
  double decision_period_s = 0.3;  // time between decisions while stopped or retreating
  int hold_decisions = 2;
  double retreat_step_m = 0.4;
  double retreat_speed_mps = 0.3;
  double max_retreat_m = 4.0;
  double feasibility_resolution_m = 0.25;  // grid of the belief's route search
  // Exploring the belief's safe set (docs/math.md#exploring-the-safe-set): when no path under
  // α exists by the belief, move at most explore_step_m along the cheapest route to the goal
  // around known danger that prices each metre with r_β > α − δ at 1 + explore_penalty,
  // stopping explore_back_off_m short of the first such point; the frontier counts as
  // explored (the infeasible verdict) when that leaves less than explore_min_m to move.
  double explore_step_m = 1.5;
  double explore_min_m = 0.25;
  double explore_back_off_m = 0.3;
  double explore_penalty = 30.0;
  // Exploring moves this fast (m/s): the robot senses every few cm and can stop within
  // v²/2a of where the belief last said safe, so a belief that is wrong is found out early.
  double explore_speed_mps = 0.2;
  // The mission also ends infeasible when, over stall_time_s of fallbacks, the belief's route
  // to the goal never got shorter by explore_min_m (no safe progress); progress_reset_s of
  // unbroken accepted plans starts the count afresh.
  double stall_time_s = 10.0;
  double progress_reset_s = 2.0;
  // A proposal refused for its next move (risk or kinematics) is tried at 1/2 and 1/4 of its
  // speed along the same path before the planner's repairs.
  bool slow_down = true;
  // The safety monitor: while the robot follows a plan, every reading re-checks the rest of
  // the move and the stopping distance after it on the updated belief
  // (PlanCheck::checkExecutionRisk); a refusal ends the move at once and the supervisor decides
  // there (slow down, repair, brake). Needs sample_spacing_m > 0 (readings during a move).
  bool safety_monitor = true;
  // false: no belief route, exploring or stall verdict of the supervisor's own — the planner
  // explores and decides the verdict itself (cautious mode's certified-set frontier); a failed
  // repair at rest holds, then retreats.
  bool explore_belief = true;
};

struct EpisodeSettings {
  Eigen::Vector2d goal = Eigen::Vector2d::Zero();
  double goal_tolerance_m = 0.25;
  // Car: the goal counts as reached only with |θ − goal_heading| ≤ goal_heading_tolerance_rad.
  double goal_heading_rad = 0.0;
  double goal_heading_tolerance_rad = 0.5;
  double goal_speed_tolerance_mps = 0.1;  // ... and at near-zero speed
  // The mission ends when the goal is reached or at this time (s after the start).
  double mission_time_limit_s = 1e9;
  SupervisorSettings supervisor;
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

// What the supervisor did at a step.
enum class StepStatus {
  kAccepted,    // the planner's proposal passed the plan check and is followed
  kRepaired,    // the proposal failed, a repair passed and is followed
  kStopped,     // nothing passed: braking to rest along the last plan
  kHolding,     // at rest, sensing and asking for repairs
  kRetreating,  // backing along the executed path
  kExploring,   // no path under α by the belief: a short move toward its safe set's frontier
  kInfeasible,  // the mission ends: no path under α by the belief
  kGoal,        // the goal is reached
};
const char* toString(StepStatus status);
// Whether the robot tracks a planner's plan after a step with this status (accepted,
// repaired, exploring) rather than the supervisor's braking, hold or retreat reference.
bool followsPlan(StepStatus status);

struct StepRecord {
  int step = 0;
  RobotState state;              // where the robot is when this plan is made
  PlanUpdate update;             // the planner's proposal (or repair) at this step
  StepStatus status = StepStatus::kAccepted;
  PlanTest rejected_by = PlanTest::kNone;  // the test the proposal failed (kNone: passed)
  std::string rejection;                   // the plan check's reason
  bool interrupted = false;  // the safety monitor ended the move that led here early
  // max r_β over the execution span of the plan the robot follows after this step, by the
  // belief at this step (0 when stopped, holding or retreating).
  double executed_plan_risk = 0.0;
  std::vector<ReferenceSample> executing;  // what the robot tracks after this step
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
  int failed_replans = 0;  // proposals the plan check refused
  int interrupts = 0;      // moves the safety monitor ended early
  int accepted = 0;        // per status, over steps ≥ 1
  int repaired = 0;
  int stopped = 0;
  int holding = 0;
  int retreating = 0;
  int exploring = 0;
  bool infeasible = false;             // the mission ended with the infeasible verdict
  std::string verdict;                 // "goal", "time_limit", "infeasible", "step_limit"
  std::string verdict_reason;
  double max_executed_plan_risk = 0.0; // max over steps of executed_plan_risk
  int triggers = 0;
  int global_searches = 0;               // steps at which the hybrid planner searched (start included)
  double global_search_median_ms = 0.0;  // their wall-clock times (search + candidate solves)
  double global_search_p95_ms = 0.0;
  double global_search_max_ms = 0.0;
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

// The plan from t0 on at `rate` (0 < rate ≤ 1) of its speed along the same path:
// t' = t0 + (t − t0)/rate, q̇' = rate·q̇ (the first sample interpolated at t0). Turn rates scale
// with the speed, so a feasible plan stays feasible; the supervisor tries 1/2 and 1/4 of a
// refused proposal's speed before repairing (SupervisorSettings::slow_down).
std::vector<ReferenceSample> slowedReference(const std::vector<ReferenceSample>& plan, double t0,
                                             double rate);

// Stopping short (docs/math.md#plan-check): the plan from the robot's state `now` on, cut so
// that the robot brakes at `deceleration` to rest stop_margin_m (of arc) short of the plan's
// point at t_fail. It follows the plan unchanged up to the last sample from which braking
// (v²/2a) still ends there, then brakes along the plan's path. Empty when even braking from
// `now` passes that point. The supervisor follows it, if it passes the plan check, when a
// proposal or a repair's candidate is refused only for a kinematic flaw it reaches later.
std::vector<ReferenceSample> stopShortReference(const std::vector<ReferenceSample>& plan,
                                                const RobotState& now, double t_fail,
                                                double deceleration, double stop_margin_m);

// The GP is the planner's belief: the planner was built with a RiskCost on the same GP, so
// the samples added here are what it sees at its next replan. risk_for_metrics evaluates
// r_β along plans for the records whether or not the planner uses it.
// check is the supervisor's plan check (its RiskCost is the belief the robot is held to; the
// campaign oracle passes one on the truth).
EpisodeResult runEpisode(const World& world, const RobotModel& robot, const HazardField& hazard,
                         const RobotState& start, const EpisodeSettings& settings,
                         const std::shared_ptr<GaussianProcess>& gp,
                         const RiskCost& risk_for_metrics, double alpha, OnlinePlanner& planner,
                         const PlanCheck& check, const EpisodeProgress& progress = {});

// The supervisor's route on the belief from start to goal (globalSearch at resolution_m over
// cells whose centre is at least clearance_m from obstacles and the world's edge).
struct BeliefRoute {
  enum class Kind {
    kToGoal,      // a path with r_β ≤ α − δ (else ≤ α) at every cell: waypoints end at the goal
    kExplore,     // none: waypoints end explore_back_off_m short of where r_β first exceeds α − δ
    kNoProgress,  // none, and exploring would move less than explore_min_m (or no route at all)
    kUnknown,     // the search proved nothing (blocked start, budget): hold and retry
  };
  Kind kind = Kind::kUnknown;
  std::vector<Eigen::Vector2d> waypoints;
  double length_m = 0.0;  // of the whole route to the goal (kToGoal, kExplore)
  std::string reason;     // for kNoProgress and kUnknown
};
BeliefRoute beliefRoute(const World& world, const RiskCost& risk, double alpha,
                        double clearance_m, const Eigen::Vector2d& start,
                        const Eigen::Vector2d& goal, const SupervisorSettings& settings);

// The fraction-quantile (0.5 = median) of values, interpolating linearly between order
// statistics at rank (n − 1)·fraction; if_empty when there are no values.
double percentile(std::vector<double> values, double fraction, double if_empty = 0.0);

// Metrics of an executed path (dense states) against the truth; exposed for tests and for
// baselines that do not run the loop.
EpisodeMetrics measureExecutedPath(const World& world, const RobotModel& robot,
                                   const HazardField& hazard, double alpha,
                                   const std::vector<RobotState>& executed, double density_m);

}  // namespace riskplan
