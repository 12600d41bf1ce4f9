#pragma once
// Cautious mode (docs/math.md#cautious-mode): instead of trusting unexplored space, the robot
// only ever plans inside the certified set {x : r_β(x) ≤ α − δ} of its belief, to the point of
// that set's frontier best by cost-to-go (certified_set.h), and arrives there at rest. Every
// plan therefore ends inside the set, so the plan check holds the whole plan (stopping
// distance included) to α, and the robot can always stop where it has certified. Sensing on
// the way grows the set; the next decision moves the target on. When no certified point is
// closer to the goal than the robot and the robot is at rest, the mission ends with the verdict
// "goal not reachable under α by what the robot can certify".
//
// At every decision (start, update, repair) the target is recomputed on the current belief
// and a fresh plan is laid along the route at the nominal speed, optimised by the same iGPMP2
// optimiser with the robot's state held; when the optimised plan fails the check and the
// unoptimised seed passes, the seed is the plan. Not thread-safe.

#include <Eigen/Core>
#include <limits>
#include <memory>
#include <vector>

#include "riskplan/optim/certified_set.h"
#include "riskplan/optim/igpmp2_planner.h"
#include "riskplan/optim/plan_check.h"

namespace riskplan {

struct CautiousPlannerSettings {
  IncrementalPlannerSettings local;
  // resolution, clearance (raised to the robot's radius + half a cell), margin δ.
  CertifiedSetSettings set;
  // The robot counts as at rest (and may be given the verdict) below this speed, m/s.
  double rest_speed_mps = 0.1;
  // The verdict also comes when, at rest, this many decisions in a row found no plan to the
  // target that passes the plan check (the set and the check's forecast disagree: the robot
  // cannot certify a move), when the certified set's least cost-to-go has not fallen by a cell
  // for stall_time_s, or after max_detours detours without it falling.
  int failures_at_rest = 2;
  double stall_time_s = 20.0;
  int max_detours = 8;
  // Car: within this distance of the goal it only turns on the spot to the goal heading (the
  // episode's goal tolerance is twice this by default).
  double goal_turn_radius_m = 0.125;
};

// At rest: a turn on the spot from at's pose to heading (the shorter way round) at rate rad/s,
// sampled every ≤ 0.05 s from at.t; positions fixed, planar velocity zero.
std::vector<ReferenceSample> pivotReference(const ReferenceSample& at, double heading, double rate);

class CautiousPlanner : public IncrementalGpmp2Planner {
 public:
  // risk_cost: the planners' risk cost (the optimiser's risk factor), not null. check: the
  // supervisor's plan check; its RiskCost is the belief the set is certified on and its α the
  // set's bound. Throws std::invalid_argument for null arguments, a check without a belief,
  // and what IncrementalGpmp2Planner and the certified set reject.
  CautiousPlanner(std::shared_ptr<const World> world, RobotModel robot,
                  CautiousPlannerSettings settings, std::shared_ptr<const RiskCost> risk_cost,
                  Eigen::VectorXd goal_q, std::shared_ptr<const PlanCheck> check);

  std::string name() const override { return "cautious"; }
  PlanUpdate start(const RobotState& state) override;
  PlanUpdate update(const RobotState& state) override;
  PlanUpdate repair(const RobotState& state, const PlanAcceptor& accept) override;

  const FrontierTarget& lastTarget() const { return target_; }

 private:
  // The target on today's belief and a plan to it that accept passes (adopted), or an
  // unusable update (with the verdict when no target reduces the cost-to-go at rest).
  PlanUpdate planToFrontier(const RobotState& state, const PlanAcceptor& accept);
  // A plan to target_ (optimised, else the route's seed) that accept passes, adopted; or the
  // unusable update of followRoute.
  PlanUpdate planToTarget(const RobotState& state, const PlanAcceptor& accept);
  // Targets tried at one decision at rest before it counts as a failed one.
  static constexpr int kTargetsPerDecision = 3;
  // A car at rest turns on the spot first when the route leaves at more than this to its heading.
  static constexpr double kPivotAboveRad = 0.3;
  PlanAcceptor checkFrom(const RobotState& state) const;
  bool atRest(const RobotState& state) const;  // planar speed ≤ rest_speed_mps
  double pivotRate() const;                    // rad/s of a turn on the spot

  CautiousPlannerSettings cautious_;
  std::shared_ptr<const PlanCheck> check_;
  FrontierTarget target_;
  int failed_at_rest_ = 0;            // consecutive decisions at rest without a passing plan
  double last_failure_t_ = -std::numeric_limits<double>::infinity();  // the last one's time
  int countFailureAt(double t);       // counts a failed decision at time t once; the count
  // The least cost-to-go of the certified set so far (m), when it last fell by a cell, and the
  // detours since.
  double best_cost_to_go_ = std::numeric_limits<double>::infinity();
  double best_time_ = 0.0;
  int detours_ = 0;
  // Frontier points the robot sensed at rest without the set growing toward the goal.
  std::vector<Eigen::Vector2d> exhausted_;
  std::vector<ReferenceSample> proposed_;  // the last plan adopted, pivots included
  CertifiedSetRecord last_record_;         // the set at the last decision
};

}  // namespace riskplan
