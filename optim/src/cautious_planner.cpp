#include "riskplan/optim/cautious_planner.h"

#include <chrono>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "riskplan/core/format.h"
#include "stopwatch.h"

namespace riskplan {

namespace {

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
  return planToFrontier(state, checkFrom(state));
}

PlanUpdate CautiousPlanner::repair(const RobotState& state, const PlanAcceptor& accept) {
  return planToFrontier(state, accept);
}

PlanUpdate CautiousPlanner::planToTarget(const RobotState& state, const PlanAcceptor& accept) {
  const bool to_goal = target_.kind == FrontierTarget::Kind::kGoal;
  PlanUpdate update = followRoute(state, target_.route, to_goal, 0.0, accept);
  if (update.plan_usable) return update;
  // The optimiser's risk factor is a soft penalty and may bend the plan out of the set; the
  // seed itself runs through certified cells.
  GlobalPath path;
  path.waypoints = target_.route;
  path.waypoints.front() = state.q.head<2>();
  for (std::size_t i = 1; i < path.waypoints.size(); ++i) {
    path.length_m += (path.waypoints[i] - path.waypoints[i - 1]).norm();
  }
  if (!(path.length_m > 1e-6)) return update;
  Eigen::VectorXd end_q = goal_q_;
  if (!to_goal) {  // at rest at the target, the car along the route's last segment
    end_q = state.q;
    end_q.head<2>() = path.waypoints.back();
    if (end_q.size() == 3) {
      const Eigen::Vector2d tangent = path.waypoints.back() - path.waypoints[path.waypoints.size() - 2];
      end_q[2] = std::atan2(tangent.y(), tangent.x());
    }
  }
  try {
    const Trajectory seed = alongPath(state, path, end_q);
    if (accept(referenceOf(seed, 0, state.t))) {
      OptimizationResult result;
      result.trajectory = seed;
      result.solver.solution_usable = true;
      adopt(state, std::move(result));
      update.plan = reference();
      update.plan_usable = true;
      update.note = "the route's seed: the optimised plan failed the check";
    }
  } catch (const std::invalid_argument&) {
    // a route whose ends do not fit the state: no plan from it
  }
  return update;
}

PlanUpdate CautiousPlanner::planToFrontier(const RobotState& state, const PlanAcceptor& accept) {
  const auto started = std::chrono::steady_clock::now();
  const Eigen::Vector2d position = state.q.head<2>();
  // Only at rest: the readings the robot takes while braking may still grow the set.
  const bool at_rest = state.q_dot.head<2>().norm() <= cautious_.rest_speed_mps;
  auto findTarget = [&] {
    target_ = frontierTarget(check_->world(), *check_->risk(), check_->settings().alpha, position,
                             goal_q_.head<2>(), cautious_.set, exhausted_);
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
        update.note = "cautious: to " + where + (update.note.rfind("the route's seed", 0) == 0
                                                     ? " (" + update.note + ")"
                                                     : "");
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
    } else if (at_rest && ++failed_at_rest_ >= cautious_.failures_at_rest) {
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
  update.replanned = true;
  update.planning_time_s = secondsSince(started);
  return update;
}

}  // namespace riskplan
