#pragma once
// Risk-aware iGPMP2 (the paper's Algorithm 2) as an OnlinePlanner: a batch plan first, then at
// every support state a warm replan of the remaining trajectory with the traversed states held.

#include <Eigen/Core>
#include <memory>

#include "riskplan/optim/trajectory.h"
#include "riskplan/optim/trajectory_optimizer.h"
#include "riskplan/sim/online_planner.h"

namespace riskplan {

struct IncrementalPlannerSettings {
  OptimizerSettings optimizer;
  // Reference handed to the simulator: GP interpolation at this many points per interval.
  int reference_points_per_interval = 20;
};

// Step k: the robot has reached support time t_k. The executed state (position, heading,
// world-frame velocity) replaces x_k, states [0, k] are held constant — in the solve only x_k
// appears, as a constant block — and x_{k+1..N−1} are re-optimised warm from the previous
// plan under the GP as it is now. x_N (the goal) is always constant.
// A replan is accepted only when Ceres reports a usable solution and the remaining plan
// passes the independent dense collision check; otherwise the last good plan is kept and the
// reason is returned in PlanUpdate::note (a colliding plan is never reported as usable).
// settings.optimizer.user_terms (cost_term.h) are added to the first plan's and every
// replan's window; settings.optimizer.compute_report is ignored (this planner runs the dense
// check on the remaining plan itself). Not thread-safe: one planner per thread.
class IncrementalGpmp2Planner : public OnlinePlanner {
 public:
  // goal_q: goal configuration (length d), reached at rest at the trajectory's end.
  // risk_cost may be null (risk-unaware planning). Throws std::invalid_argument for a goal of
  // the wrong length, reference_points_per_interval < 0, or what TrajectoryOptimizer rejects.
  // update() throws std::invalid_argument unless state.t is the next support time.
  IncrementalGpmp2Planner(std::shared_ptr<const World> world, RobotModel robot,
                          IncrementalPlannerSettings settings,
                          std::shared_ptr<const RiskCost> risk_cost, Eigen::VectorXd goal_q);

  std::string name() const override { return "igpmp2"; }
  PlanUpdate start(const RobotState& state) override;
  PlanUpdate update(const RobotState& state) override;
  double nextMoveEndTime(const RobotState& state) const override;

  const Trajectory& trajectory() const { return plan_; }  // the plan being followed
  int currentIndex() const { return current_; }           // k: last support state reached
  const OptimizationResult& lastResult() const { return last_result_; }
  const TrajectoryOptimizer& optimizer() const { return optimizer_; }

 private:
  // Executed state written into the plan's layout; θ unwrapped to the plan's branch.
  Eigen::VectorXd heldState(const RobotState& state, int index) const;
  // The remaining plan [current_, N] as the simulator's time-stamped reference.
  std::vector<ReferenceSample> reference() const;
  // Dense check of the remaining plan only (traversed states are history, not a plan).
  PlanReport checkRemaining(const Trajectory& trajectory) const;

  TrajectoryOptimizer optimizer_;
  IncrementalPlannerSettings settings_;
  Eigen::VectorXd goal_q_;
  Trajectory plan_;
  OptimizationResult last_result_;
  int current_ = 0;
  double start_time_ = 0.0;
};

}  // namespace riskplan
