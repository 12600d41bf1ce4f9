#include "riskplan/optim/igpmp2_planner.h"
#include "riskplan/core/format.h"
#include "stopwatch.h"

#include <chrono>
#include <cmath>
#include <stdexcept>

namespace riskplan {

namespace {

constexpr double kTwoPi = 6.283185307179586;

// Equal positions and, for the car, headings equal modulo 2π (a plan may end on another branch).
bool sameConfiguration(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  if (a.size() != b.size() || (a.head<2>() - b.head<2>()).norm() > 0.0) return false;
  return a.size() < 3 || std::abs(std::remainder(a[2] - b[2], kTwoPi)) < 1e-12;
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
  if (!(settings_.replan_budget_s > 0.0)) {
    throw std::invalid_argument("IncrementalGpmp2Planner: replan_budget_s = " +
                                formatNumber(settings_.replan_budget_s) +
                                " must be positive (infinity: unbounded)");
  }
}

Eigen::VectorXd IncrementalGpmp2Planner::heldState(const RobotState& state, int index,
                                                   const Trajectory* on) const {
  const Trajectory& branch = on != nullptr ? *on : plan_;
  const int d = optimizer_.robot().configurationDim();
  Eigen::VectorXd x(2 * d);
  x << state.q, state.q_dot;
  if (d == 3 && branch.numStates() > index) {
    // The trajectory's θ is unwrapped; keep the executed heading on the plan's branch.
    const double planned = branch.q(index)[2];
    x[2] += kTwoPi * std::round((planned - x[2]) / kTwoPi);
  }
  return x;
}

std::vector<ReferenceSample> IncrementalGpmp2Planner::reference() const {
  return referenceOf(plan_, current_, start_time_);
}

std::vector<ReferenceSample> IncrementalGpmp2Planner::referenceOf(const Trajectory& trajectory,
                                                                  int from,
                                                                  double start_time) const {
  const int d = trajectory.configurationDim();
  const int points = settings_.reference_points_per_interval;
  std::vector<ReferenceSample> reference;
  reference.reserve(static_cast<std::size_t>(trajectory.numIntervals() - from) * (points + 1) + 1);
  const double dt = trajectory.dt();
  for (int i = from; i <= trajectory.numIntervals(); ++i) {
    const int inner = i < trajectory.numIntervals() ? points + 1 : 1;
    for (int j = 0; j < inner; ++j) {
      const double t = trajectory.time(i) + dt * j / (points + 1);
      const Eigen::VectorXd x =
          j == 0 ? Eigen::VectorXd(trajectory.x(i)) : trajectory.interpolate(t);
      reference.push_back({start_time + t, x.head(d), x.tail(d)});
    }
  }
  return reference;
}

DenseCheck IncrementalGpmp2Planner::checkRemaining(const Trajectory& trajectory) const {
  return checkRemainingOf(trajectory, current_);
}

DenseCheck IncrementalGpmp2Planner::checkRemainingOf(const Trajectory& trajectory, int from) const {
  const int remaining = trajectory.numIntervals() - from;
  if (remaining <= 0) return optimizer_.evaluatePlan(trajectory);
  Trajectory tail(trajectory.configurationDim(), remaining, trajectory.dt());
  for (int i = 0; i <= remaining; ++i) tail.setState(i, trajectory.x(from + i));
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
  if (last_result_.solver.solution_usable) retimeIfOffPace(state, nullptr);
  const DenseCheck check = checkRemaining(plan_);

  PlanUpdate update;
  update.replanned = true;
  update.solver_iterations = last_result_.solver.iterations;
  update.plan_usable = last_result_.solver.solution_usable && check.collision_free;
  if (!last_result_.solver.solution_usable) {
    update.note = "initial plan: solver failed: " + last_result_.solver.solver_report;
  } else if (!check.collision_free) {
    update.note = "initial plan: not collision-free by the dense check (clearance " +
                  formatNumber(check.min_clearance_m) + " m)";
  }
  update.plan = reference();
  update.planning_time_s = secondsSince(started);
  return update;
}

double IncrementalGpmp2Planner::intervalDuration() const {
  return plan_.numStates() > 0
             ? plan_.dt()
             : optimizer_.settings().total_time_s / optimizer_.settings().num_intervals;
}

int IncrementalGpmp2Planner::intervalsAt(double length_m, double speed_mps, double dt) const {
  const int intervals = speed_mps > 0.0 ? static_cast<int>(std::ceil(length_m / (speed_mps * dt)))
                                        : optimizer_.settings().num_intervals;
  const int cap = std::max(2, settings_.max_interval_ratio * optimizer_.settings().num_intervals);
  return std::max(2, std::min(intervals, cap));
}

double IncrementalGpmp2Planner::nominalSpeed() const {
  if (settings_.nominal_speed_mps > 0.0) return settings_.nominal_speed_mps;
  const OptimizerSettings& o = optimizer_.settings();
  return o.max_speed_mps.value_or(0.0);
}

std::vector<Eigen::VectorXd> IncrementalGpmp2Planner::remainingWaypoints() const {
  std::vector<Eigen::VectorXd> waypoints;
  for (int i = current_ + 1; i <= plan_.numIntervals(); ++i) waypoints.push_back(plan_.q(i));
  return waypoints;
}

Trajectory IncrementalGpmp2Planner::retimed(const RobotState& state,
                                            std::vector<Eigen::VectorXd> waypoints) const {
  const double dt = intervalDuration();
  waypoints.insert(waypoints.begin(), state.q);
  if (waypoints.size() < 2 || !sameConfiguration(waypoints.back(), goal_q_)) {
    waypoints.push_back(goal_q_);
  }
  double length = 0.0;
  for (std::size_t i = 1; i < waypoints.size(); ++i) {
    length += (waypoints[i].head<2>() - waypoints[i - 1].head<2>()).norm();
  }
  const int intervals = intervalsAt(length, nominalSpeed(), dt);
  Trajectory trajectory = polylineTrajectory(waypoints, intervals, intervals * dt);
  trajectory.setState(0, heldState(state, 0, &trajectory));
  return trajectory;
}

void IncrementalGpmp2Planner::adopt(const RobotState& state, OptimizationResult result) {
  plan_ = result.trajectory;
  last_result_ = std::move(result);
  start_time_ = state.t;
  current_ = 0;
}

void IncrementalGpmp2Planner::retimeIfOffPace(const RobotState& state, PlanUpdate* update) {
  const double speed = nominalSpeed();
  if (!(settings_.nominal_speed_mps > 0.0) || !(speed > 0.0)) return;
  const int remaining = plan_.numIntervals() - current_;
  if (remaining < 1) return;
  double length = 0.0;
  const Trajectory dense = densify(plan_, 4);
  for (int i = current_ * 5 + 1; i < dense.numStates(); ++i) {
    length += (dense.q(i).head<2>() - dense.q(i - 1).head<2>()).norm();
  }
  const double time_left = remaining * plan_.dt();
  // Late: L > extend_ratio·v·T_rem. Slow: L < slow_ratio·v·T_rem with at least slow_slack_s
  // more than L/v left (docs/math.md#plan-check, "Flexible arrival").
  const bool late = length > settings_.extend_ratio * speed * time_left;
  const bool slow = length < settings_.slow_ratio * speed * time_left &&
                    time_left - length / speed >= settings_.slow_slack_s;
  if (!late && !slow) return;
  const double budget_left = budgetLeft();
  if (!(budget_left > 0.0)) return;
  OptimizationResult result =
      optimizer_.optimize(retimed(state, remainingWaypoints()), 1, budget_left);
  if (!result.solver.solution_usable) return;
  const DenseCheck check = checkRemainingOf(result.trajectory, 0);
  if (!check.collision_free) return;
  const int added = result.trajectory.numIntervals() - remaining;
  adopt(state, std::move(result));
  if (update != nullptr) {
    update->note = "horizon re-timed at the nominal speed (" + std::string(added >= 0 ? "+" : "") +
                   std::to_string(added) + " intervals)";
  }
}

PlanUpdate IncrementalGpmp2Planner::repair(const RobotState& state, const PlanAcceptor& accept) {
  const auto started = std::chrono::steady_clock::now();
  std::vector<Trajectory> initial;
  if (plan_.numStates() > 0 && current_ < plan_.numIntervals()) {
    initial.push_back(retimed(state, remainingWaypoints()));
  }
  const Trajectory line = retimed(state, {});
  initial.push_back(line);
  for (double offset : settings_.repair_offsets_m) {
    Trajectory bent = straightLineTrajectory(state.q, goal_q_, line.numIntervals(),
                                             line.totalTime(), offset);
    bent.setState(0, line.x(0));
    initial.push_back(std::move(bent));
  }
  PlanUpdate update = firstAccepted(state, initial, accept, "repaired", "repair failed");
  update.planning_time_s = secondsSince(started);
  return update;
}

PlanUpdate IncrementalGpmp2Planner::firstAccepted(const RobotState& state,
                                                  const std::vector<Trajectory>& initial,
                                                  const PlanAcceptor& accept,
                                                  const std::string& accepted_note,
                                                  const std::string& failed_note) {
  PlanUpdate update;
  update.replanned = true;
  update.plan_usable = false;
  std::string last_reason = "no initialisation gave a usable solution";
  startBudget();
  const Trajectory previous = plan_;
  const int previous_current = current_;
  const double previous_start = start_time_;
  for (std::size_t k = 0; k < initial.size(); ++k) {
    const double budget_left = budgetLeft();
    if (!(budget_left > 0.0)) {
      last_reason = "the replan budget of " + formatNumber(1e3 * settings_.replan_budget_s) +
                    " ms was spent after " + std::to_string(k) + " of " +
                    std::to_string(initial.size()) + " initialisations";
      break;
    }
    OptimizationResult result = optimizer_.optimize(initial[k], 1, budget_left);
    update.solver_iterations += result.solver.iterations;
    if (!result.solver.solution_usable) continue;
    // Tentatively adopt to build the reference the acceptor judges; restore on refusal.
    adopt(state, std::move(result));
    std::vector<ReferenceSample> candidate = reference();
    if (accept(candidate)) {
      update.plan_usable = true;
      update.note = accepted_note + " (initialisation " + std::to_string(k + 1) + " of " +
                    std::to_string(initial.size()) + ")";
      update.plan = std::move(candidate);
      return update;
    }
    last_reason = "no initialisation passed the plan check";
    plan_ = previous;
    current_ = previous_current;
    start_time_ = previous_start;
  }
  update.note = failed_note + ": " + last_reason;
  update.plan = plan_.numStates() > 0 ? reference() : std::vector<ReferenceSample>{};
  return update;
}

Trajectory IncrementalGpmp2Planner::alongPath(const RobotState& state, const GlobalPath& path,
                                              const Eigen::VectorXd& end_q,
                                              double speed_mps) const {
  const double dt = intervalDuration();
  const double speed = speed_mps > 0.0 ? speed_mps : nominalSpeed() > 0.0 ? nominalSpeed() : 0.5;
  const int intervals = intervalsAt(path.length_m, speed, dt);
  Trajectory t = initialTrajectoryFromPath(path, state.q, end_q, intervals,
                                           path.length_m / (intervals * dt));
  t.setState(0, heldState(state, 0, &t));
  return t;
}

PlanUpdate IncrementalGpmp2Planner::followRoute(const RobotState& state,
                                                const std::vector<Eigen::Vector2d>& route,
                                                bool ends_at_goal, double speed_mps,
                                                const PlanAcceptor& accept) {
  const auto started = std::chrono::steady_clock::now();
  PlanUpdate update;
  update.plan_usable = false;
  GlobalPath path;
  path.waypoints = route;
  if (!path.waypoints.empty()) path.waypoints.front() = state.q.head<2>();
  if (ends_at_goal && !path.waypoints.empty()) path.waypoints.back() = goal_q_.head<2>();
  for (std::size_t i = 1; i < path.waypoints.size(); ++i) {
    path.length_m += (path.waypoints[i] - path.waypoints[i - 1]).norm();
  }
  if (path.waypoints.size() < 2 || !(path.length_m > 1e-6)) {
    update.note = "route: too short to follow";
    return update;
  }
  Eigen::VectorXd end_q = goal_q_;
  if (!ends_at_goal) {  // at rest at the route's end, the car along its last segment
    end_q = state.q;
    end_q.head<2>() = path.waypoints.back();
    if (end_q.size() == 3) {
      const Eigen::Vector2d tangent =
          path.waypoints.back() - path.waypoints[path.waypoints.size() - 2];
      end_q[2] = std::atan2(tangent.y(), tangent.x());
    }
  }
  try {
    update = firstAccepted(state, {alongPath(state, path, end_q, speed_mps)}, accept,
                           ends_at_goal ? "route on the belief" : "exploring",
                           ends_at_goal ? "route on the belief failed" : "exploring failed");
  } catch (const std::invalid_argument& e) {
    update.note = std::string("route: ") + e.what();
  }
  update.planning_time_s = secondsSince(started);
  return update;
}

void IncrementalGpmp2Planner::startBudget() { call_started_ = std::chrono::steady_clock::now(); }

double IncrementalGpmp2Planner::budgetLeft() const {
  if (!std::isfinite(settings_.replan_budget_s)) return settings_.replan_budget_s;
  return settings_.replan_budget_s -
         std::chrono::duration<double>(std::chrono::steady_clock::now() - call_started_).count();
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
                                formatNumber(state.t) + " s is not support time t_" +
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
  startBudget();
  // Spent already (a budget under the setup time): the solve stops at its first iteration.
  OptimizationResult result =
      optimizer_.optimize(candidate, k + 1, std::max(0.0, budgetLeft()));
  if (result.solver.termination_type == ceres::NO_CONVERGENCE &&
      result.solver.solve_time_s >= settings_.replan_budget_s) {
    update.note = "replan budget of " + formatNumber(1e3 * settings_.replan_budget_s) +
                  " ms ran out after " + std::to_string(result.solver.iterations) +
                  " iterations: best iterate";
  }
  update.replanned = true;
  update.solver_iterations = result.solver.iterations;
  const DenseCheck check =
      result.solver.solution_usable ? checkRemaining(result.trajectory) : DenseCheck{};
  if (result.solver.solution_usable && check.collision_free) {
    plan_ = result.trajectory;
    last_result_ = std::move(result);
    retimeIfOffPace(state, &update);
  } else {
    // Keep the last good plan, with the executed state written in so the held part is true.
    update.note = result.solver.solution_usable
                      ? "replan rejected: remaining plan not collision-free by the dense check"
                      : "replan failed: " + result.solver.solver_report;
    plan_ = candidate;
    update.plan_usable = checkRemaining(plan_).collision_free;
  }
  update.plan = reference();
  update.planning_time_s = secondsSince(started);
  return update;
}

}  // namespace riskplan
