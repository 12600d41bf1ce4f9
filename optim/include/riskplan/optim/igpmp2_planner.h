#pragma once
// Risk-aware iGPMP2 (the paper's Algorithm 2) as an OnlinePlanner: a batch plan first, then at
// every support state a warm replan of the remaining trajectory with the traversed states held.

#include <Eigen/Core>
#include <chrono>
#include <limits>
#include <memory>

#include "riskplan/optim/global_search.h"
#include "riskplan/optim/trajectory.h"
#include "riskplan/optim/trajectory_optimizer.h"
#include "riskplan/optim/online_planner.h"

namespace riskplan {

struct IncrementalPlannerSettings {
  OptimizerSettings optimizer;
  // Reference handed to the simulator: GP interpolation at this many points per interval.
  int reference_points_per_interval = 20;

  // Flexible arrival: when the remaining plan is longer than nominal_speed_mps can cover in
  // the remaining time (by more than extend_ratio), the plan is re-timed at the nominal speed
  // over more intervals of the same Δ (at most max_interval_ratio × the optimiser's
  // num_intervals). 0 = off. A re-timed plan may end after the mission's time limit: the
  // robot never speeds up to beat it (a plan squeezed into the time left drove a car at 3.4×
  // its nominal speed into a flank it could not brake before); the episode ends at the limit.
  double nominal_speed_mps = 0.0;
  double extend_ratio = 1.15;
  // ... and when it is slower than slow_ratio × the nominal speed with at least slow_slack_s
  // to spare, it is re-timed over fewer intervals. Without this a horizon lengthened for a
  // detour the optimiser then dropped kept its time: a car crawled 6 m in 25 s at 0.24 m/s
  // against its 0.53 nominal and ran out of mission time.
  double slow_ratio = 0.8;
  double slow_slack_s = 2.0;
  int max_interval_ratio = 20;
  // repair(): lateral bends (m, sin profile to the line's left; negative = right) of the
  // straight line from the robot to the goal, tried after the re-timed last plan and the line.
  std::vector<double> repair_offsets_m{1.0, -1.0, 2.5, -2.5};
  // Bounded step: the wall-clock budget of each planning call — update() (with its re-timing),
  // and each repair() or followRoute() — shared by the solves inside it. A solve that runs out
  // returns its best iterate, which the plan check then judges; a repair stops trying
  // initialisations once the budget is spent, and the supervisor brakes or holds. A decision
  // step that replans and then repairs takes about two budgets plus the dense checks. Per
  // call, not per step: a step budget spent by the replan left no repair at all. Infinite =
  // unbounded (the default), and only then are runs reproducible across machines; at 10 ms
  // the shipped car scenario ends infeasible (docs/results.md, bounded replan step).
  double replan_budget_s = std::numeric_limits<double>::infinity();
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
  // the wrong length, reference_points_per_interval < 0, replan_budget_s ≤ 0 or NaN, or what
  // TrajectoryOptimizer rejects.
  // update() throws std::invalid_argument unless state.t is the next support time.
  IncrementalGpmp2Planner(std::shared_ptr<const World> world, RobotModel robot,
                          IncrementalPlannerSettings settings,
                          std::shared_ptr<const RiskCost> risk_cost, Eigen::VectorXd goal_q);

  std::string name() const override { return "igpmp2"; }
  PlanUpdate start(const RobotState& state) override;
  PlanUpdate update(const RobotState& state) override;
  // Restarts from state (held as x_0 of a new trajectory at the same Δ) and tries, in order:
  // the last plan's remaining path re-timed from state, the straight line to the goal, and the
  // line bent by each of repair_offsets_m; the first whose solution is usable and that accept
  // passes is adopted. (HybridPlanner tries the global search's candidates first.)
  PlanUpdate repair(const RobotState& state, const PlanAcceptor& accept) override;
  // Initial trajectory along the route at speed_mps (≤ 0: the nominal speed;
  // initialTrajectoryFromPath; the
  // car's end heading is the route's last tangent unless it ends at the goal), optimised with
  // state held, adopted when usable and accepted.
  PlanUpdate followRoute(const RobotState& state, const std::vector<Eigen::Vector2d>& route,
                         bool ends_at_goal, double speed_mps,
                                                const PlanAcceptor& accept) override;
  double nextMoveEndTime(const RobotState& state) const override;

  const Trajectory& trajectory() const { return plan_; }  // the plan being followed
  int currentIndex() const { return current_; }           // k: last support state reached
  const OptimizationResult& lastResult() const { return last_result_; }
  const TrajectoryOptimizer& optimizer() const { return optimizer_; }

 protected:
  // Executed state written into the plan's layout; θ unwrapped to the plan's branch.
  Eigen::VectorXd heldState(const RobotState& state, int index,
                            const Trajectory* on = nullptr) const;
  // The remaining plan [current_, N] as the simulator's time-stamped reference.
  std::vector<ReferenceSample> reference() const;
  // The same for any trajectory: states [from, N], times offset by start_time.
  std::vector<ReferenceSample> referenceOf(const Trajectory& trajectory, int from,
                                           double start_time) const;
  // Dense check of the remaining plan only (traversed states are history, not a plan).
  DenseCheck checkRemaining(const Trajectory& trajectory) const;
  DenseCheck checkRemainingOf(const Trajectory& trajectory, int from) const;
  // Flexible arrival: re-times the plan from state when it is late or slow (see settings).
  void retimeIfOffPace(const RobotState& state, PlanUpdate* update);
  // A new trajectory from state through the given positions (configurations) to the goal at
  // the nominal speed: x_0 = state, Δ kept, N' = ⌈L/(v Δ)⌉ (capped, see max_interval_ratio).
  Trajectory retimed(const RobotState& state, std::vector<Eigen::VectorXd> waypoints) const;
  // The remaining support configurations q_{k+1..N} of the plan (for re-timing).
  std::vector<Eigen::VectorXd> remainingWaypoints() const;
  // Makes a usable restart solution the plan: times restart at state.t, k = 0.
  void adopt(const RobotState& state, OptimizationResult result);
  // Optimises each initial trajectory in turn (state held) and adopts the first usable one
  // that accept passes; the plan is unchanged when none does.
  PlanUpdate firstAccepted(const RobotState& state, const std::vector<Trajectory>& initial,
                           const PlanAcceptor& accept, const std::string& accepted_note,
                           const std::string& failed_note);
  // Initial trajectory along a path at the nominal speed from state to end_q (see above).
  Trajectory alongPath(const RobotState& state, const GlobalPath& path,
                       const Eigen::VectorXd& end_q, double speed_mps = 0.0) const;
  double nominalSpeed() const;
  // N' = ⌈length/(speed·Δ)⌉ (the optimiser's N when speed is 0), within [2, the
  // max_interval_ratio cap]: the interval count of a plan re-timed or laid along a path.
  int intervalsAt(double length_m, double speed_mps, double dt) const;
  double intervalDuration() const;  // Δ of the plan, or of the first plan before there is one
  // Seconds left of replan_budget_s in the current planning call (startBudget() at its start).
  void startBudget();
  double budgetLeft() const;

  TrajectoryOptimizer optimizer_;
  IncrementalPlannerSettings settings_;
  Eigen::VectorXd goal_q_;
  Trajectory plan_;
  OptimizationResult last_result_;
  int current_ = 0;
  double start_time_ = 0.0;
  std::chrono::steady_clock::time_point call_started_;  // of the current planning call
};

}  // namespace riskplan
