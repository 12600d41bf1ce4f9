#include "riskplan/optim/incremental_planner.h"

#include <chrono>
#include <cmath>
#include <stdexcept>

namespace riskplan {

namespace {

constexpr double kTwoPi = 6.283185307179586;

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

IncrementalGpmp2Planner::IncrementalGpmp2Planner(std::shared_ptr<const World> world,
                                                 RobotModel robot,
                                                 IncrementalPlannerSettings settings,
                                                 std::shared_ptr<const RiskCost> risk_cost,
                                                 Eigen::VectorXd goal_q)
    : optimizer_(
          std::move(world), std::move(robot),
          [&] {
            OptimizerSettings s = settings.optimizer;
            s.compute_report = false;  // this planner checks the remaining plan itself
            return s;
          }(),
          std::move(risk_cost)),
      settings_(std::move(settings)),
      goal_q_(std::move(goal_q)) {
  if (goal_q_.size() != optimizer_.robot().configurationDim()) {
    throw std::invalid_argument("IncrementalGpmp2Planner: goal has " +
                                std::to_string(goal_q_.size()) + " values, the robot needs " +
                                std::to_string(optimizer_.robot().configurationDim()));
  }
  if (settings_.reference_points_per_interval < 0) {
    throw std::invalid_argument("IncrementalGpmp2Planner: reference_points_per_interval < 0");
  }
}

Eigen::VectorXd IncrementalGpmp2Planner::heldState(const RobotState& state, int index) const {
  const int d = optimizer_.robot().configurationDim();
  Eigen::VectorXd x(2 * d);
  x << state.q, state.q_dot;
  if (d == 3) {
    // The trajectory's θ is unwrapped; keep the executed heading on the plan's branch.
    const double planned = plan_.q(index)[2];
    x[2] += kTwoPi * std::round((planned - x[2]) / kTwoPi);
  }
  return x;
}

std::vector<ReferenceSample> IncrementalGpmp2Planner::reference() const {
  const int d = plan_.configurationDim();
  const int points = settings_.reference_points_per_interval;
  std::vector<ReferenceSample> reference;
  reference.reserve(static_cast<std::size_t>(plan_.numIntervals() - current_) * (points + 1) + 1);
  const double dt = plan_.dt();
  for (int i = current_; i <= plan_.numIntervals(); ++i) {
    const int inner = i < plan_.numIntervals() ? points + 1 : 1;
    for (int j = 0; j < inner; ++j) {
      const double t = plan_.time(i) + dt * j / (points + 1);
      const Eigen::VectorXd x = j == 0 ? Eigen::VectorXd(plan_.x(i)) : plan_.interpolate(t);
      reference.push_back({start_time_ + t, x.head(d), x.tail(d)});
    }
  }
  return reference;
}

PlanReport IncrementalGpmp2Planner::checkRemaining(const Trajectory& trajectory) const {
  const int remaining = trajectory.numIntervals() - current_;
  if (remaining <= 0) return optimizer_.evaluatePlan(trajectory);
  Trajectory tail(trajectory.configurationDim(), remaining, trajectory.dt());
  for (int i = 0; i <= remaining; ++i) tail.setState(i, trajectory.x(current_ + i));
  return optimizer_.evaluatePlan(tail);
}

PlanUpdate IncrementalGpmp2Planner::start(const RobotState& state) {
  const auto started = std::chrono::steady_clock::now();
  start_time_ = state.t;
  current_ = 0;
  Trajectory initial = optimizer_.initialTrajectory(state.q, goal_q_);
  // The robot may start moving: its measured state is the start state.
  initial.setState(0, [&] {
    Eigen::VectorXd x(initial.stateDim());
    x << state.q, state.q_dot;
    return x;
  }());
  last_result_ = optimizer_.optimize(initial, 1);
  plan_ = last_result_.trajectory;
  const PlanReport check = checkRemaining(plan_);

  PlanUpdate update;
  update.replanned = true;
  update.solver_iterations = last_result_.report.iterations;
  update.plan_usable = last_result_.report.solution_usable && check.collision_free;
  if (!last_result_.report.solution_usable) {
    update.note = "initial plan: solver failed: " + last_result_.report.solver_report;
  } else if (!check.collision_free) {
    update.note = "initial plan: not collision-free by the dense check (clearance " +
                  std::to_string(check.min_clearance_m) + " m)";
  }
  update.plan = reference();
  update.planning_time_s = secondsSince(started);
  return update;
}

double IncrementalGpmp2Planner::nextMoveEndTime(const RobotState& /*state*/) const {
  const int next = std::min(current_ + 1, plan_.numIntervals());
  return start_time_ + plan_.time(next);
}

PlanUpdate IncrementalGpmp2Planner::update(const RobotState& state) {
  const auto started = std::chrono::steady_clock::now();
  const int k = std::min(current_ + 1, plan_.numIntervals());
  if (std::abs(state.t - (start_time_ + plan_.time(k))) > 1e-6) {
    throw std::invalid_argument("IncrementalGpmp2Planner::update: robot time " +
                                std::to_string(state.t) + " s is not support time t_" +
                                std::to_string(k));
  }
  Trajectory candidate = plan_;
  candidate.setState(k, heldState(state, k));
  current_ = k;

  PlanUpdate update;
  if (k >= plan_.numIntervals()) {  // at the goal time: nothing left to plan
    plan_ = candidate;
    update.plan = reference();
    update.planning_time_s = secondsSince(started);
    return update;
  }
  OptimizationResult result = optimizer_.optimize(candidate, k + 1);
  update.replanned = true;
  update.solver_iterations = result.report.iterations;
  const PlanReport check =
      result.report.solution_usable ? checkRemaining(result.trajectory) : PlanReport{};
  if (result.report.solution_usable && check.collision_free) {
    plan_ = result.trajectory;
    last_result_ = std::move(result);
  } else {
    // Keep the last good plan, with the executed state written in so the held part is true.
    update.note = result.report.solution_usable
                      ? "replan rejected: remaining plan not collision-free by the dense check"
                      : "replan failed: " + result.report.solver_report;
    plan_ = candidate;
    update.plan_usable = checkRemaining(plan_).collision_free;
  }
  update.plan = reference();
  update.planning_time_s = secondsSince(started);
  return update;
}

}  // namespace riskplan
