#include "riskplan/optim/cautious_planner.h"

#include <chrono>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "riskplan/core/format.h"
#include "stopwatch.h"

namespace riskplan {

namespace {

constexpr double kTwoPi = 6.283185307179586;

const char* kindName(FrontierTarget::Kind kind) {
  switch (kind) {
    case FrontierTarget::Kind::kGoal: return "goal";
    case FrontierTarget::Kind::kFrontier: return "frontier";
    case FrontierTarget::Kind::kDetour: return "detour";
    case FrontierTarget::Kind::kNoProgress: return "no_progress";
  }
  return "?";
}

}  // namespace

CautiousPlanner::CautiousPlanner(std::shared_ptr<const World> world, RobotModel robot,
                                 CautiousPlannerSettings settings,
                                 std::shared_ptr<const RiskCost> risk_cost, Eigen::VectorXd goal_q,
                                 std::shared_ptr<const PlanCheck> check)
    : IncrementalGpmp2Planner(std::move(world), robot, settings.local, std::move(risk_cost),
                              std::move(goal_q)),
      cautious_(std::move(settings)),
      check_(std::move(check)) {
  if (!check_ || !check_->risk()) {
    throw std::invalid_argument("CautiousPlanner: needs a plan check with a belief (risk cost)");
  }
  if (!(cautious_.set.resolution_m > 0.0) || !(cautious_.set.margin >= 0.0)) {
    throw std::invalid_argument("CautiousPlanner: resolution must be positive and margin >= 0");
  }
  cautious_.set.clearance_m =
      std::max(cautious_.set.clearance_m, robot.boundingRadius() + 0.5 * cautious_.set.resolution_m);
}

bool CautiousPlanner::atRest(const RobotState& state) const {
  return state.q_dot.head<2>().norm() <= cautious_.rest_speed_mps;
}

// Turns on the spot run at 80 % of the plan check's turn-rate limit.
double CautiousPlanner::pivotRate() const { return 0.8 * check_->settings().max_turn_rate_radps; }

PlanAcceptor CautiousPlanner::checkFrom(const RobotState& state) const {
  const double decision = state.t + intervalDuration();
  return [this, t = state.t, decision](const std::vector<ReferenceSample>& plan) {
    return check_->check(plan, t, decision).accepted;
  };
}

PlanUpdate CautiousPlanner::start(const RobotState& state) { return planToFrontier(state, checkFrom(state)); }

PlanUpdate CautiousPlanner::update(const RobotState& state) {
  // The executed state becomes the held x_k, as in iGPMP2, so that a failed plan leaves the
  // previous one (from k on) for the supervisor to judge.
  const int k = std::min(currentIndex() + 1, plan_.numIntervals());
  if (std::abs(state.t - (start_time_ + plan_.time(k))) > 1e-6) {
    throw std::invalid_argument("CautiousPlanner::update: robot time " + formatNumber(state.t) +
                                " s is not support time t_" + std::to_string(k));
  }
  plan_.setState(k, heldState(state, k));
  current_ = k;
  if (k >= plan_.numIntervals() && !proposed_.empty() && proposed_.back().t > state.t + 1e-6) {
    // At the trajectory's end with the turn to the goal heading still to do: keep it.
    PlanUpdate keep;
    keep.plan = proposed_;
    keep.note = "cautious: turning on the spot to the goal heading";
    keep.certified = last_record_;
    return keep;
  }
  return planToFrontier(state, checkFrom(state));
}

PlanUpdate CautiousPlanner::repair(const RobotState& state, const PlanAcceptor& accept) {
  return planToFrontier(state, accept);
}

std::vector<ReferenceSample> pivotReference(const ReferenceSample& at, double heading, double rate) {
  std::vector<ReferenceSample> out{at};
  out.front().q_dot = Eigen::VectorXd::Zero(at.q.size());
  const double turn = std::remainder(heading - at.q[2], kTwoPi);
  if (!(std::abs(turn) > 1e-3) || !(rate > 0.0)) return out;
  const double duration = std::abs(turn) / rate;
  const int pieces = std::max(2, static_cast<int>(std::ceil(duration / 0.05)));
  for (int k = 0; k <= pieces; ++k) {
    ReferenceSample r = out.front();
    r.t = at.t + duration * k / pieces;
    r.q[2] = at.q[2] + turn * k / pieces;
    r.q_dot[2] = k < pieces ? std::copysign(rate, turn) : 0.0;
    if (k == 0) {
      out.front() = r;
    } else {
      out.push_back(std::move(r));
    }
  }
  return out;
}

int CautiousPlanner::countFailureAt(double t) {
  // The supervisor's repair at the same decision is the same attempt, not a second one.
  if (t != last_failure_t_) ++failed_at_rest_;
  last_failure_t_ = t;
  return failed_at_rest_;
}

PlanUpdate CautiousPlanner::planToTarget(const RobotState& state, const PlanAcceptor& accept) {
  const bool to_goal = target_.kind == FrontierTarget::Kind::kGoal;
  PlanUpdate update;
  update.replanned = true;
  update.plan_usable = false;
  if (to_goal && goal_q_.size() == 3 && atRest(state) &&
      (state.q.head<2>() - goal_q_.head<2>()).norm() <= cautious_.goal_turn_radius_m) {
    // At the goal but not along its heading: turn on the spot (the trajectory is not replaced;
    // the supervisor decides again when the turn is done).
    std::vector<ReferenceSample> turn =
        pivotReference({state.t, state.q, state.q_dot}, goal_q_[2],
                       pivotRate());
    if (turn.size() >= 2 && accept(turn)) {
      proposed_ = turn;
      update.plan = std::move(turn);
      update.plan_usable = true;
      update.note = "turning on the spot to the goal heading";
    } else {
      update.note = "the turn to the goal heading does not pass the plan check";
    }
    return update;
  }
  GlobalPath path;
  path.waypoints = target_.route;
  path.waypoints.front() = state.q.head<2>();
  if (to_goal) path.waypoints.back() = goal_q_.head<2>();
  for (std::size_t i = 1; i < path.waypoints.size(); ++i) {
    path.length_m += (path.waypoints[i] - path.waypoints[i - 1]).norm();
  }
  if (path.waypoints.size() < 2 || !(path.length_m > 1e-6)) {
    update.note = "the route is too short to follow";
    return update;
  }
  // At rest at the target, the car along the route's last segment — at the goal too, where it
  // then turns on the spot to the goal's heading (arriving along the goal heading would need
  // room to manoeuvre that the certified set need not have).
  Eigen::VectorXd end_q = to_goal ? goal_q_ : state.q;
  end_q.head<2>() = path.waypoints.back();
  if (end_q.size() == 3) {
    const Eigen::Vector2d tangent = path.waypoints.back() - path.waypoints[path.waypoints.size() - 2];
    end_q[2] = std::atan2(tangent.y(), tangent.x());
  }
  // A car at rest facing away from the route first turns on the spot (a unicycle can): the
  // certified set about a few readings is a few decimetres wide, too small to turn in while
  // driving within the slip limit.
  RobotState from = state;
  std::vector<ReferenceSample> pivot;
  if (state.q.size() == 3 && atRest(state)) {
    const Eigen::Vector2d first = path.waypoints[1] - path.waypoints[0];
    const double turn = std::remainder(std::atan2(first.y(), first.x()) - state.q[2], kTwoPi);
    const double rate = pivotRate();
    if (std::abs(turn) > kPivotAboveRad && rate > 0.0) {
      pivot = pivotReference({state.t, state.q, Eigen::VectorXd::Zero(3)}, state.q[2] + turn, rate);
      from.t = pivot.back().t;
      from.q = pivot.back().q;
      from.q_dot.setZero();
    }
  }
  // The reference the robot tracks: the pivot (if any), the trajectory from `from`, and at the
  // goal the turn to its heading.
  auto withPivot = [&](const Trajectory& trajectory) {
    std::vector<ReferenceSample> plan = pivot;
    std::vector<ReferenceSample> drive = referenceOf(trajectory, 0, from.t);
    plan.insert(plan.end(), drive.begin() + (pivot.empty() ? 0 : 1), drive.end());
    if (to_goal && goal_q_.size() == 3) {
      const std::vector<ReferenceSample> turn =
          pivotReference(plan.back(), goal_q_[2], pivotRate());
      plan.insert(plan.end(), turn.begin() + 1, turn.end());
    }
    return plan;
  };
  try {
    const Trajectory seed = alongPath(from, path, end_q);
    OptimizationResult optimised = optimizer_.optimize(seed, 1);
    update.solver_iterations = optimised.solver.iterations;
    // The optimiser's risk factor is a soft penalty and may bend the plan out of the set; the
    // seed itself runs through certified cells, so it is the fallback.
    std::vector<ReferenceSample> plan;
    if (optimised.solver.solution_usable && accept(plan = withPivot(optimised.trajectory))) {
      update.note = pivot.empty() ? "" : "turning on the spot first";
    } else if (accept(plan = withPivot(seed))) {
      optimised.trajectory = seed;
      optimised.solver.solution_usable = true;
      update.note = std::string("the route's seed: the optimised plan failed the check") +
                    (pivot.empty() ? "" : "; turning on the spot first");
    } else {
      update.note = "no plan passed the plan check";
      return update;
    }
    adopt(from, std::move(optimised));
    proposed_ = plan;
    update.plan = std::move(plan);
    update.plan_usable = true;
  } catch (const std::invalid_argument& e) {
    update.note = std::string("route: ") + e.what();  // ends that do not fit the state
  }
  return update;
}

PlanUpdate CautiousPlanner::planToFrontier(const RobotState& state, const PlanAcceptor& accept) {
  const auto started = std::chrono::steady_clock::now();
  const Eigen::Vector2d position = state.q.head<2>();
  // Only at rest: the readings the robot takes while braking may still grow the set.
  const bool at_rest = atRest(state);
  // The belief does not change within a decision: classify once, re-target per exhausted point.
  const CertifiedGrid cells =
      classifyCells(check_->world(), *check_->risk(), check_->settings().alpha, cautious_.set);
  auto findTarget = [&] {
    target_ = frontierTarget(cells, position, goal_q_.head<2>(), cautious_.set, exhausted_);
  };
  findTarget();
  if (at_rest && target_.kind == FrontierTarget::Kind::kDetour) {
    // The robot has sensed here and nothing nearer the goal came of it: here is exhausted.
    exhausted_.push_back(position);
    ++detours_;
    findTarget();
  }
  if (!(target_.best_cost_to_go_m >= best_cost_to_go_ - cautious_.set.resolution_m)) {
    best_cost_to_go_ = target_.best_cost_to_go_m;
    best_time_ = state.t;
    detours_ = 0;
  }
  const bool stalled =
      state.t - best_time_ > cautious_.stall_time_s || detours_ > cautious_.max_detours;

  PlanUpdate update;
  update.plan_usable = false;  // until a plan to a target passes
  const std::string verdict = "goal not reachable under alpha by what the robot can certify: ";
  std::string why;  // the verdict's reason, when there is one
  std::string unreached;  // targets no plan reached
  if (target_.kind != FrontierTarget::Kind::kNoProgress && !(at_rest && stalled)) {
    // At rest a target no plan reaches under the check (its forecast may refuse what the grid
    // certified) is exhausted and the next one tried; moving, the supervisor decides.
    for (int attempt = 0; attempt < (at_rest ? kTargetsPerDecision : 1); ++attempt) {
      const std::string where =
          std::string(target_.kind == FrontierTarget::Kind::kGoal     ? "the goal"
                      : target_.kind == FrontierTarget::Kind::kDetour ? "a detour frontier point"
                                                                       : "the frontier") +
          " at " + formatPoint(target_.target, 2);
      update = planToTarget(state, accept);
      if (update.plan_usable) {
        update.note = "cautious: to " + where + (update.note.empty() ? "" : " (" + update.note + ")");
        break;
      }
      unreached += (unreached.empty() ? "" : ", ") + where;
      if (!at_rest || target_.kind == FrontierTarget::Kind::kGoal) break;
      exhausted_.push_back(target_.target);
      findTarget();
      if (target_.kind == FrontierTarget::Kind::kNoProgress) break;
    }
  }
  if (!update.plan_usable) {
    if (target_.kind == FrontierTarget::Kind::kNoProgress) {
      why = target_.reason;
    } else if (stalled) {
      why = "its certified set came no nearer the goal (" + formatNumber(best_cost_to_go_) +
            " m to go) in " + formatNumber(state.t - best_time_) + " s and " +
            std::to_string(detours_) + " detours";
    } else if (at_rest && countFailureAt(state.t) >= cautious_.failures_at_rest) {
      why = "no move toward " + unreached + " passes the plan check";
    }
    update.note = "cautious: " + (why.empty() ? "no plan to " + unreached + " passed the plan check" : why);
    if (at_rest && !why.empty()) update.infeasible = verdict + why;
  } else {
    failed_at_rest_ = 0;
  }
  CertifiedSetRecord record;
  record.area_m2 = target_.certified_area_m2;
  record.reachable_area_m2 = target_.reachable_area_m2;
  const bool none = target_.kind == FrontierTarget::Kind::kNoProgress;
  record.target = none ? position : target_.target;
  record.target_cost_to_go_m = none ? target_.robot_cost_to_go_m : target_.target_cost_to_go_m;
  record.kind = kindName(target_.kind);
  update.certified = record;
  last_record_ = record;
  update.replanned = true;
  update.planning_time_s = secondsSince(started);
  return update;
}

}  // namespace riskplan
