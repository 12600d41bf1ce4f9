#include "riskplan/core/format.h"
#include "riskplan/optim/bitstar_planner.h"

#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/util/Console.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "riskplan/core/collision_checker.h"

namespace riskplan {

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace {


void requirePositive(double value, const char* name) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(std::string("BitStarPlanner: ") + name +
                                " must be positive and finite, got " + formatNumber(value));
  }
}

const BitStarPlannerSettings& validated(const BitStarPlannerSettings& s, const RobotModel& robot) {
  if (robot.type() != RobotType::kPoint) {
    throw std::invalid_argument(
        "BitStarPlanner: only the point robot is supported (got robot type '" +
        toString(robot.type()) + "'); use the trajectory optimiser for the car");
  }
  requirePositive(s.budget_s, "budget_s");
  requirePositive(s.speed_mps, "speed_mps");
  requirePositive(s.step_distance_m, "step_distance_m");
  requirePositive(s.reference_spacing_m, "reference_spacing_m");
  requirePositive(s.motion_check_resolution_m, "motion_check_resolution_m");
  requirePositive(s.rewire_factor, "rewire_factor");
  if (s.max_iterations < 0) {
    throw std::invalid_argument("BitStarPlanner: max_iterations must be ≥ 0, got " +
                                std::to_string(s.max_iterations));
  }
  if (!(s.clearance_margin_m >= 0.0) || !std::isfinite(s.clearance_margin_m)) {
    throw std::invalid_argument("BitStarPlanner: clearance_margin_m must be ≥ 0, got " +
                                formatNumber(s.clearance_margin_m));
  }
  if (s.samples_per_batch == 0u) {
    throw std::invalid_argument("BitStarPlanner: samples_per_batch must be positive");
  }
  return s;
}

ReplanTriggerParameters triggerParameters(const RiskCost& risk, double trigger_beta) {
  const double beta = risk.parameters().beta;
  return {risk.parameters().metric, beta, trigger_beta == 0.0 ? kDefaultTriggerBetaFraction * beta : trigger_beta};
}

Eigen::Vector2d toEigen(const ob::State* state) {
  const auto* s = state->as<ob::RealVectorStateSpace::StateType>();
  return {s->values[0], s->values[1]};
}

// Valid: inside the (shrunk) space bounds and SDF clearance above the required distance.
class SdfValidityChecker : public ob::StateValidityChecker {
 public:
  SdfValidityChecker(const ob::SpaceInformationPtr& si, const SignedDistanceField* sdf,
                     double required_clearance_m)
      : ob::StateValidityChecker(si), sdf_(sdf), required_(required_clearance_m) {}

  bool isValid(const ob::State* state) const override {
    return si_->satisfiesBounds(state) && sdf_->distance(toEigen(state)) > required_;
  }

  double clearance(const ob::State* state) const override {
    return sdf_->distance(toEigen(state)) - required_;
  }

 private:
  const SignedDistanceField* sdf_;  // owned by the planner's World copy
  double required_;
};

}  // namespace

struct BitStarPlanner::Ompl {
  std::shared_ptr<ob::RealVectorStateSpace> space;
  ob::SpaceInformationPtr si;
  ob::ProblemDefinitionPtr pdef;
  std::shared_ptr<og::BITstar> bitstar;
  std::unique_ptr<CollisionChecker> collision;
  double required_clearance_m = 0.0;
  std::vector<std::pair<double, double>> cost_history;
  std::chrono::steady_clock::time_point solve_start;
};

BitStarPlanner::BitStarPlanner(const World& world, const RobotModel& robot, RiskCost risk,
                               Eigen::Vector2d goal, BitStarPlannerSettings settings)
    : world_(world),
      robot_(robot),
      risk_(std::move(risk)),
      goal_(std::move(goal)),
      settings_(validated(settings, robot)),
      integral_(std::make_shared<RiskLineIntegral>(risk_, settings_.integral)),
      trigger_(risk_.gpHandle(), triggerParameters(risk_, settings_.trigger_beta)),
      ompl_(std::make_unique<Ompl>()) {
  if (settings_.quiet_ompl) ompl::msg::setLogLevel(ompl::msg::LOG_WARN);

  const double radius = robot_.boundingRadius();
  Ompl& o = *ompl_;
  o.required_clearance_m = radius + settings_.clearance_margin_m;
  o.collision = std::make_unique<CollisionChecker>(world_);

  // The robot's disc has to stay inside the world bounds, as the dense check requires.
  const Eigen::Vector2d low = world_.bounds.min.array() + radius;
  const Eigen::Vector2d high = world_.bounds.max.array() - radius;
  if (!(low.array() < high.array()).all()) {
    throw std::invalid_argument("BitStarPlanner: world bounds too small for robot radius " +
                                formatNumber(radius));
  }
  o.space = std::make_shared<ob::RealVectorStateSpace>(2u);
  ob::RealVectorBounds bounds(2u);
  bounds.setLow(0, low.x());
  bounds.setLow(1, low.y());
  bounds.setHigh(0, high.x());
  bounds.setHigh(1, high.y());
  o.space->setBounds(bounds);
  o.si = std::make_shared<ob::SpaceInformation>(o.space);
  o.si->setStateValidityChecker(
      std::make_shared<SdfValidityChecker>(o.si, &world_.sdf, o.required_clearance_m));
  // Fraction of the space's maximum extent (the bounds' diagonal).
  o.si->setStateValidityCheckingResolution(settings_.motion_check_resolution_m /
                                           o.space->getMaximumExtent());
  o.si->setup();

  ob::ScopedState<ob::RealVectorStateSpace> goal_state(o.space);
  goal_state[0] = goal_.x();
  goal_state[1] = goal_.y();
  if (!o.si->isValid(goal_state.get())) {
    throw std::invalid_argument("BitStarPlanner: goal " + formatPoint(goal_) +
                                " is outside the bounds shrunk by the robot radius or within " +
                                formatNumber(o.required_clearance_m) + " m of an obstacle");
  }
  o.pdef = std::make_shared<ob::ProblemDefinition>(o.si);
  o.pdef->setGoalState(goal_state.get(), 1e-9);
  if (settings_.objective == BitStarObjective::kRiskLineIntegral) {
    o.pdef->setOptimizationObjective(
        makeRiskLineIntegralObjective(o.si, integral_, settings_.sampler));
  } else {
    o.pdef->setOptimizationObjective(makePathLengthObjective(o.si, settings_.sampler));
  }
  Ompl* raw = ompl_.get();
  o.pdef->setIntermediateSolutionCallback([raw](const ob::Planner*,
                                                const std::vector<const ob::State*>&,
                                                const ob::Cost cost) {
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - raw->solve_start).count();
    raw->cost_history.emplace_back(elapsed, cost.value());
  });

  // "kBITstar" is OMPL's name for the k-nearest variant; any other name makes setup warn.
  o.bitstar = std::make_shared<og::BITstar>(o.si, settings_.use_k_nearest ? "kBITstar" : "BITstar");
  o.bitstar->setUseKNearest(settings_.use_k_nearest);
  o.bitstar->setSamplesPerBatch(settings_.samples_per_batch);
  o.bitstar->setRewireFactor(settings_.rewire_factor);
  o.bitstar->setProblemDefinition(o.pdef);
}

BitStarPlanner::~BitStarPlanner() = default;

std::vector<ReferenceSample> BitStarPlanner::timeParameterise(
    const std::vector<Eigen::Vector2d>& path, double t0, double speed_mps, double spacing_m) {
  std::vector<ReferenceSample> out;
  if (path.empty()) return out;
  double s = 0.0;
  auto push = [&](const Eigen::Vector2d& q, const Eigen::Vector2d& q_dot) {
    out.push_back({t0 + s / speed_mps, Eigen::VectorXd(q), Eigen::VectorXd(q_dot)});
  };
  for (std::size_t k = 1; k < path.size(); ++k) {
    const Eigen::Vector2d delta = path[k] - path[k - 1];
    const double length = delta.norm();
    if (length == 0.0) continue;
    const Eigen::Vector2d velocity = speed_mps * delta / length;
    const int n = std::max(1, static_cast<int>(std::ceil(length / spacing_m)));
    const double s_segment = s;
    for (int j = 0; j < n; ++j) {
      const double fraction = static_cast<double>(j) / n;
      s = s_segment + fraction * length;
      push(path[k - 1] + fraction * delta, velocity);
    }
    s = s_segment + length;
  }
  push(path.back(), Eigen::Vector2d::Zero());  // at rest at the goal
  return out;
}

BitStarSolution BitStarPlanner::solve(const Eigen::Vector2d& from, double budget_s,
                                      int max_iterations) {
  const double budget = budget_s > 0.0 ? budget_s : settings_.budget_s;
  const int cap = max_iterations > 0 ? max_iterations : settings_.max_iterations;
  Ompl& o = *ompl_;
  BitStarSolution out;
  ++num_solves_;

  ob::ScopedState<ob::RealVectorStateSpace> start(o.space);
  start[0] = from.x();
  start[1] = from.y();
  if (!o.si->isValid(start.get())) {
    out.message = "start " + formatPoint(from) +
                  " is invalid (outside the shrunk bounds or SDF clearance ≤ " +
                  formatNumber(o.required_clearance_m) + " m)";
    return out;
  }
  if ((goal_ - from).norm() <= 1e-9) {
    out.solved = true;
    out.path = {from, goal_};
    out.cost = 0.0;
    return out;
  }

  const std::uint64_t evaluations_before = integral_->evaluations();
  // The straight segment is the optimum when it is collision-free and costs its length (f = 1
  // all along it; always, for the path-length objective): no path costs less than its length,
  // since f ≥ 1. It is returned without BIT*, whose capped search can end on a longer path
  // there, and whose pruning is most fragile on such a trivial solution (see
  // RiskLineIntegral::motionCostHeuristic; ompl/ompl#949).
  ob::ScopedState<ob::RealVectorStateSpace> goal_state(o.space);
  goal_state[0] = goal_.x();
  goal_state[1] = goal_.y();
  const auto solve_start = std::chrono::steady_clock::now();
  const double straight_length = (goal_ - from).norm();
  if (o.si->checkMotion(start.get(), goal_state.get())) {
    const double straight_cost = settings_.objective == BitStarObjective::kRiskLineIntegral
                                     ? integral_->motionCost(from, goal_)
                                     : straight_length;
    constexpr double kExactHeuristicTolerance = 1e-9;  // relative: the quadrature's rounding
    if (straight_cost <= straight_length * (1.0 + kExactHeuristicTolerance)) {
      out.solved = true;
      out.path = {from, goal_};
      out.cost = straight_cost;
      out.length_m = straight_length;
      out.cost_evaluations = integral_->evaluations() - evaluations_before;
      out.planning_time_s =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - solve_start).count();
      return out;
    }
  }

  // The paper's replan: clear the search completely, new start, old solutions dropped.
  o.pdef->clearSolutionPaths();
  o.pdef->clearStartStates();
  o.pdef->addStartState(start.get());
  o.bitstar->clear();
  o.cost_history.clear();

  og::BITstar* bitstar = o.bitstar.get();
  ob::PlannerTerminationCondition ptc = ob::timedPlannerTerminationCondition(budget);
  if (cap > 0) {
    const auto limit = static_cast<unsigned int>(cap);
    ptc = ob::plannerOrTerminationCondition(ptc, ob::PlannerTerminationCondition([bitstar, limit] {
                                              return bitstar->numIterations() >= limit;
                                            }));
  }
  o.solve_start = std::chrono::steady_clock::now();
  const ob::PlannerStatus status = o.bitstar->solve(ptc);
  out.planning_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - o.solve_start).count();
  out.iterations = static_cast<int>(bitstar->numIterations());
  out.cost_evaluations = integral_->evaluations() - evaluations_before;
  out.cost_history = o.cost_history;

  if (status != ob::PlannerStatus::EXACT_SOLUTION || !o.pdef->hasExactSolution()) {
    std::ostringstream why;
    why << "BIT* found no exact solution within " << budget << " s";
    if (cap > 0) why << " / " << cap << " iterations";
    why << " (status: " << status.asString() << ", " << out.iterations << " iterations)";
    out.message = why.str();
    return out;
  }
  const auto& path = *o.pdef->getSolutionPath()->as<og::PathGeometric>();
  out.path.reserve(path.getStateCount());
  for (std::size_t i = 0; i < path.getStateCount(); ++i)
    out.path.push_back(toEigen(path.getState(i)));
  out.solved = true;
  out.cost = bitstar->bestCost().value();
  for (std::size_t i = 1; i < out.path.size(); ++i) {
    out.length_m += (out.path[i] - out.path[i - 1]).norm();
  }
  return out;
}

PlanUpdate BitStarPlanner::replan(const RobotState& state, const char* what) {
  PlanUpdate update;
  const BitStarSolution solution = solve(state.q.head<2>());
  update.planning_time_s = solution.planning_time_s;
  update.solver_iterations = solution.iterations;
  if (!solution.solved) {
    update.note = std::string(what) + " failed: " + solution.message;
  } else {
    std::vector<ReferenceSample> plan = timeParameterise(
        solution.path, state.t, settings_.speed_mps, settings_.reference_spacing_m);
    std::vector<Eigen::VectorXd> configurations;
    configurations.reserve(plan.size());
    for (const ReferenceSample& s : plan) configurations.push_back(s.q);
    const CollisionReport report = ompl_->collision->check(
        robot_, densifyPolyline(configurations, settings_.motion_check_resolution_m));
    if (!report.collision_free) {
      update.note = std::string(what) + " rejected: dense collision check fails at " +
                    formatPoint(report.first_collision_point);
    } else {
      plan_ = std::move(plan);
      plan_path_ = solution.path;
      plan_cost_ = solution.cost;
      plan_usable_ = true;
      update.replanned = true;
      std::vector<Eigen::Vector2d> points;
      points.reserve(plan_.size());
      for (const ReferenceSample& s : plan_) points.push_back(s.q.head<2>());
      trigger_.snapshot(std::move(points));
    }
  }
  update.plan_usable = plan_usable_;
  update.plan = plan_;
  update.plan_cost = plan_cost_;
  return update;
}

PlanUpdate BitStarPlanner::start(const RobotState& state) {
  if (state.q.size() != 2) {
    throw std::invalid_argument("BitStarPlanner::start: point robot state must have q of size 2");
  }
  plan_.clear();
  plan_path_.clear();
  plan_cost_ = std::numeric_limits<double>::infinity();
  plan_usable_ = false;
  return replan(state, "first plan");
}

PlanUpdate BitStarPlanner::update(const RobotState& state) {
  if (plan_.empty()) return replan(state, "first plan");  // the first one failed: retry
  PlanUpdate update;
  if (settings_.event_trigger) {
    // Remaining plan: samples at or after the robot's time.
    const auto first = std::lower_bound(plan_.begin(), plan_.end(), state.t - 1e-9,
                                        [](const ReferenceSample& s, double t) { return s.t < t; });
    const auto fired = trigger_.check(static_cast<std::size_t>(first - plan_.begin()));
    if (fired) {
      update = replan(state, "replan");
      update.replan_trigger = fired->point;
      return update;
    }
  }
  update.plan_usable = plan_usable_;
  update.plan = plan_;
  return update;
}

PlanUpdate BitStarPlanner::repair(const RobotState& state, const PlanAcceptor& accept) {
  const std::vector<ReferenceSample> previous_plan = plan_;
  const std::vector<Eigen::Vector2d> previous_path = plan_path_;
  const double previous_cost = plan_cost_;
  PlanUpdate update = replan(state, "repair");
  if (update.replanned && accept(update.plan)) {
    update.note = "repaired (a new BIT* solve)";
    return update;
  }
  if (update.replanned) {  // refused: the previous plan stays the planner's
    plan_ = previous_plan;
    plan_path_ = previous_path;
    plan_cost_ = previous_cost;
    update.note = "repair failed: the new BIT* plan does not pass the plan check";
  }
  update.plan_usable = false;
  update.replanned = true;
  return update;
}

double BitStarPlanner::nextMoveEndTime(const RobotState& state) const {
  const double t = state.t + settings_.step_distance_m / settings_.speed_mps;
  return plan_.empty() ? t : std::min(t, plan_.back().t);
}

}  // namespace riskplan
