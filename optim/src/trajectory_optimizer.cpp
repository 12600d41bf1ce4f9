#include "riskplan/optim/trajectory_optimizer.h"

#include <ceres/problem.h>
#include <ceres/solver.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "riskplan/factors/gp_motion_model.h"
#include "riskplan/factors/gp_prior_factor.h"
#include "riskplan/factors/interpolated_obstacle_factor.h"
#include "riskplan/factors/interpolated_risk_factor.h"
#include "riskplan/factors/nonholonomic_factor.h"
#include "riskplan/factors/obstacle_factor.h"
#include "riskplan/factors/risk_factor.h"
#include "riskplan/factors/velocity_limit_factor.h"

namespace riskplan {
namespace {

void requirePositive(double value, const char* name) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(std::string("OptimizerSettings.") + name + " = " +
                                std::to_string(value) + " must be positive and finite");
  }
}

void validateSettings(const OptimizerSettings& s) {
  if (s.num_intervals < 1) {
    throw std::invalid_argument("OptimizerSettings.num_intervals = " +
                                std::to_string(s.num_intervals) + " must be at least 1");
  }
  requirePositive(s.total_time_s, "total_time_s");
  requirePositive(s.obstacle_sigma, "obstacle_sigma");
  if (!(s.obstacle_epsilon_m >= 0.0) || !std::isfinite(s.obstacle_epsilon_m)) {
    throw std::invalid_argument(
        "OptimizerSettings.obstacle_epsilon_m = " + std::to_string(s.obstacle_epsilon_m) +
        " must be finite and non-negative");
  }
  if (s.interpolation_points < 0) {
    throw std::invalid_argument("OptimizerSettings.interpolation_points = " +
                                std::to_string(s.interpolation_points) + " must be non-negative");
  }
  requirePositive(s.risk_sigma, "risk_sigma");
  requirePositive(s.nonholonomic_sigma, "nonholonomic_sigma");
  if (s.max_speed_mps) requirePositive(*s.max_speed_mps, "max_speed_mps");
  requirePositive(s.speed_sigma, "speed_sigma");
  if (!std::isfinite(s.tie_break_offset_m)) {
    throw std::invalid_argument("OptimizerSettings.tie_break_offset_m must be finite");
  }
  if (s.max_iterations < 0) {
    throw std::invalid_argument("OptimizerSettings.max_iterations = " +
                                std::to_string(s.max_iterations) + " must be non-negative");
  }
  requirePositive(s.function_tolerance, "function_tolerance");
  requirePositive(s.gradient_tolerance, "gradient_tolerance");
  requirePositive(s.parameter_tolerance, "parameter_tolerance");
  requirePositive(s.max_solver_time_s, "max_solver_time_s");
  if (s.num_threads < 1) {
    throw std::invalid_argument("OptimizerSettings.num_threads = " + std::to_string(s.num_threads) +
                                " must be at least 1");
  }
  for (std::size_t i = 0; i < s.user_terms.size(); ++i) {
    if (s.user_terms[i] == nullptr) {
      throw std::invalid_argument("OptimizerSettings.user_terms[" + std::to_string(i) +
                                  "] is null");
    }
  }
  if (!(s.report_max_step_m >= 0.0) || !std::isfinite(s.report_max_step_m)) {
    throw std::invalid_argument(
        "OptimizerSettings.report_max_step_m = " + std::to_string(s.report_max_step_m) +
        " must be finite and non-negative");
  }
}

std::shared_ptr<const World> requireWorld(std::shared_ptr<const World> world) {
  if (world == nullptr) throw std::invalid_argument("TrajectoryOptimizer: world is null");
  return world;
}

ceres::Solver::Options solverOptions(const OptimizerSettings& s) {
  ceres::Solver::Options options;
  options.minimizer_type = ceres::TRUST_REGION;
  options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  options.linear_solver_type = s.linear_solver;
  options.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  options.max_num_iterations = s.max_iterations;
  options.function_tolerance = s.function_tolerance;
  options.gradient_tolerance = s.gradient_tolerance;
  options.parameter_tolerance = s.parameter_tolerance;
  options.max_solver_time_in_seconds = s.max_solver_time_s;
  options.num_threads = s.num_threads;
  options.logging_type = s.log_progress ? ceres::PER_MINIMIZER_ITERATION : ceres::SILENT;
  options.minimizer_progress_to_stdout = s.log_progress;
  return options;
}

// A residual term kept for the per-kind cost breakdown (evaluated directly, which is cheaper
// than a Problem::Evaluate per kind). The Problem owns both functions.
struct Term {
  const ceres::CostFunction* cost_function;
  const double* blocks[2];
  const ceres::LossFunction* loss = nullptr;  // user terms only
};

enum FactorKind { kPrior, kObstacle, kRisk, kNonholonomic, kVelocity, kUser, kNumFactorKinds };

struct WindowTerms {
  std::vector<Term> terms[kNumFactorKinds];
};

// What the user's CostTerms add to: the window's problem, shapes checked by CostTermContext.
class WindowContext final : public CostTermContext {
 public:
  WindowContext(Trajectory& trajectory, int first_free, std::vector<double> interpolation_times,
                ceres::Problem& problem, std::vector<Term>& terms)
      : CostTermContext(trajectory, first_free, std::move(interpolation_times)),
        trajectory_(trajectory),
        problem_(problem),
        terms_(terms) {}

 private:
  void addBlock(std::unique_ptr<ceres::CostFunction> cost,
                std::unique_ptr<ceres::LossFunction> loss, int a, int b) override {
    double* x_a = trajectory_.state(a);
    double* x_b = b < 0 ? nullptr : trajectory_.state(b);
    // The Problem takes ownership (ProblemOptions' default TAKE_OWNERSHIP) and deletes both
    // when the window's solve ends.
    ceres::CostFunction* f = cost.release();
    ceres::LossFunction* rho = loss.release();
    if (x_b == nullptr) {
      problem_.AddResidualBlock(f, rho, x_a);
    } else {
      problem_.AddResidualBlock(f, rho, x_a, x_b);
    }
    terms_.push_back(Term{f, {x_a, x_b}, rho});
  }

  Trajectory& trajectory_;
  ceres::Problem& problem_;
  std::vector<Term>& terms_;
};

// The problem of one optimisation window, built in this one place: states [held, N] with
// held = first_free − 1 and the goal N constant, every factor that touches a free state.
template <int D>
struct WindowBuilder {
  const SignedDistanceField& sdf;
  const RobotModel& robot;
  const OptimizerSettings& settings;
  const ConfigMatrix<D> qc;
  const std::shared_ptr<const RiskCost> risk_cost;  // null: no risk factors

  WindowTerms build(Trajectory& trajectory, int first_free, ceres::Problem& problem) const {
    WindowTerms window;
    const int n = trajectory.numIntervals();
    const int held = first_free - 1;
    const double dt = trajectory.dt();
    const int m = settings.interpolation_points;
    const bool risk = risk_cost != nullptr;

    auto add = [&](FactorKind kind, ceres::CostFunction* f, double* a, double* b = nullptr) {
      if (b == nullptr) {
        problem.AddResidualBlock(f, nullptr, a);
      } else {
        problem.AddResidualBlock(f, nullptr, a, b);
      }
      window.terms[kind].push_back(Term{f, {a, b}});
    };

    for (int i = held; i <= n; ++i) problem.AddParameterBlock(trajectory.state(i), 2 * D);
    problem.SetParameterBlockConstant(trajectory.state(held));
    problem.SetParameterBlockConstant(trajectory.state(n));

    for (int i = held; i < n; ++i) {
      double* x_i = trajectory.state(i);
      double* x_next = trajectory.state(i + 1);
      add(kPrior, new GpPriorFactor<D>(dt, qc), x_i, x_next);
      for (int j = 1; j <= m; ++j) {
        const double tau = j * dt / (m + 1);
        add(kObstacle,
            new InterpolatedObstacleFactor<D>(sdf, robot, settings.obstacle_epsilon_m,
                                              settings.obstacle_sigma, dt, tau),
            x_i, x_next);
        if (risk && settings.risk_at_interpolated_points) {
          add(kRisk, new InterpolatedRiskFactor<D>(risk_cost, settings.risk_sigma, dt, tau), x_i,
              x_next);
        }
      }
    }
    for (int i = first_free; i < n; ++i) {
      double* x = trajectory.state(i);
      add(kObstacle,
          new ObstacleFactor<D>(sdf, robot, settings.obstacle_epsilon_m, settings.obstacle_sigma),
          x);
      if (risk) add(kRisk, new RiskFactor<D>(risk_cost, settings.risk_sigma), x);
      if constexpr (D == 3) {  // d = 3 is the car (ObstacleFactor<3> checks the robot)
        add(kNonholonomic, new NonholonomicFactor(settings.nonholonomic_sigma), x);
      }
      if (settings.max_speed_mps) {
        add(kVelocity, new VelocityLimitFactor<D>(*settings.max_speed_mps, settings.speed_sigma),
            x);
      }
    }
    // User terms last, so that every factor of a window is built in this one function and
    // shows up in the per-kind cost breakdown.
    if (!settings.user_terms.empty()) {
      std::vector<double> taus;
      for (int j = 1; j <= m; ++j) taus.push_back(j * dt / (m + 1));
      WindowContext context(trajectory, first_free, std::move(taus), problem, window.terms[kUser]);
      for (const std::shared_ptr<const CostTerm>& term : settings.user_terms) {
        term->addResiduals(context);
      }
    }
    return window;
  }
};

double termsCost(const std::vector<Term>& terms, std::vector<double>& scratch) {
  double cost = 0.0;
  for (const Term& term : terms) {
    scratch.resize(static_cast<std::size_t>(term.cost_function->num_residuals()));
    if (!term.cost_function->Evaluate(term.blocks, scratch.data(), nullptr)) {
      return std::numeric_limits<double>::quiet_NaN();
    }
    double squared_norm = 0.0;
    for (double r : scratch) squared_norm += r * r;
    if (term.loss == nullptr) {
      cost += 0.5 * squared_norm;
    } else {
      double rho[3];
      term.loss->Evaluate(squared_norm, rho);
      cost += 0.5 * rho[0];
    }
  }
  return cost;
}

FactorCosts factorCosts(const WindowTerms& window) {
  std::vector<double> scratch;
  FactorCosts costs;
  costs.prior = termsCost(window.terms[kPrior], scratch);
  costs.obstacle = termsCost(window.terms[kObstacle], scratch);
  costs.risk = termsCost(window.terms[kRisk], scratch);
  costs.nonholonomic = termsCost(window.terms[kNonholonomic], scratch);
  costs.velocity = termsCost(window.terms[kVelocity], scratch);
  costs.user = termsCost(window.terms[kUser], scratch);
  costs.total =
      costs.prior + costs.obstacle + costs.risk + costs.nonholonomic + costs.velocity + costs.user;
  return costs;
}

// States [first, N] of a trajectory as a trajectory of their own (times shift by t_first).
Trajectory tail(const Trajectory& trajectory, int first) {
  if (first == 0) return trajectory;
  Trajectory out(trajectory.configurationDim(), trajectory.numIntervals() - first, trajectory.dt());
  std::copy(trajectory.data().begin() + static_cast<std::ptrdiff_t>(first) * trajectory.stateDim(),
            trajectory.data().end(), out.state(0));
  return out;
}

// Fills the dense-check block of *report; shared by the optimiser and the free evaluatePlan.
// time_offset_s: absolute time of the trajectory's first state.
void denseCheck(const CollisionChecker& checker, const World& world, const RobotModel& robot,
                const Trajectory& trajectory, double time_offset_s, const RiskCost* risk_cost,
                double max_step_m, PlanReport* report_out) {
  PlanReport& report = *report_out;
  if (trajectory.numIntervals() < 1) return;
  if (!(max_step_m > 0.0)) max_step_m = 0.5 * world.occupancy.resolution();
  const int d = trajectory.configurationDim();

  // Interior points per interval so that every sphere centre moves at most max_step_m between
  // checks: bound each interval's sphere travel by |Δp| + max|offset|·|Δθ| over a fine probe
  // sampling, with a 10 % margin for the probe's chord shortfall.
  double max_offset = 0.0;
  for (const BodySphere& sphere : robot.spheres()) {
    max_offset = std::max(max_offset, sphere.offset.norm());
  }
  constexpr int kProbeSteps = 16;
  constexpr double kProbeMargin = 1.1;
  const Trajectory probe = densify(trajectory, kProbeSteps - 1);
  // A plan that leaves the world (or is not finite, e.g. a diverged solve) fails the check
  // outright: the dense check would count it as a collision anyway, and densifying a plan that
  // jumps by kilometres at max_step_m would exhaust memory.
  for (int k = 0; k < probe.numStates(); ++k) {
    const Eigen::Vector2d p = probe.q(k).head<2>();
    if (!p.allFinite() || !world.bounds.contains(p)) {
      report.evaluated = true;
      report.collision_free = false;
      report.inside_bounds = false;
      report.min_clearance_m = -kMaxReportedClearance;  // "no clearance at all"
      report.first_collision_time_s = time_offset_s + probe.time(k);
      report.num_dense_points = probe.numStates();
      return;
    }
  }
  double max_interval_travel = 0.0;
  for (int i = 0; i < trajectory.numIntervals(); ++i) {
    double travel = 0.0;
    for (int j = 0; j < kProbeSteps; ++j) {
      const int k = i * kProbeSteps + j;
      travel += (probe.q(k + 1).head<2>() - probe.q(k).head<2>()).norm();
      if (d == 3) travel += max_offset * std::abs(probe.q(k + 1)[2] - probe.q(k)[2]);
    }
    max_interval_travel = std::max(max_interval_travel, travel);
  }
  const int points_per_interval =
      std::max(0, static_cast<int>(std::ceil(kProbeMargin * max_interval_travel / max_step_m)) - 1);
  const Trajectory dense = densify(trajectory, points_per_interval);

  const std::vector<Eigen::VectorXd> qs = configurations(dense);
  const CollisionReport collision = checker.check(robot, qs);
  report.evaluated = true;
  report.collision_free = collision.collision_free;
  report.inside_bounds = collision.inside_bounds;
  report.min_clearance_m = collision.min_clearance;
  report.first_collision_time_s = collision.first_collision_index < 0
                                      ? -1.0
                                      : time_offset_s + dense.time(collision.first_collision_index);
  report.path_length_m = polylineLength(dense);
  report.num_dense_points = dense.numStates();

  if (risk_cost != nullptr) {
    report.risk_evaluated = true;
    report.max_risk = -std::numeric_limits<double>::infinity();
    for (int i = 0; i < dense.numStates(); ++i) {
      const Eigen::Vector2d p = dense.q(i).head<2>();
      const double r = risk_cost->risk(p);
      if (r > report.max_risk) {
        report.max_risk = r;
        report.max_risk_point = p;
      }
    }
  }
  if (robot.type() == RobotType::kCar) {
    for (int i = 0; i < dense.numStates(); ++i) {
      const double* x = dense.state(i);
      const double speed = std::hypot(x[3], x[4]);
      if (speed < kSlipMinSpeedMps) continue;
      const double lateral = x[4] * std::cos(x[2]) - x[3] * std::sin(x[2]);
      const double longitudinal = x[3] * std::cos(x[2]) + x[4] * std::sin(x[2]);
      report.max_slip_angle_rad = std::max(report.max_slip_angle_rad,
                                           std::atan2(std::abs(lateral), std::abs(longitudinal)));
    }
  }
}

}  // namespace

TrajectoryOptimizer::TrajectoryOptimizer(std::shared_ptr<const World> world, RobotModel robot,
                                         OptimizerSettings settings,
                                         std::shared_ptr<const RiskCost> risk_cost)
    : world_(requireWorld(std::move(world))),
      robot_(std::move(robot)),
      settings_(std::move(settings)),
      risk_cost_(std::move(risk_cost)),
      checker_(*world_) {
  validateSettings(settings_);
  const int d = robot_.configurationDim();
  if (settings_.qc.size() == 0) {
    qc_ = Eigen::MatrixXd::Identity(d, d);
  } else if (settings_.qc.rows() != d || settings_.qc.cols() != d) {
    throw std::invalid_argument("OptimizerSettings.qc is " + std::to_string(settings_.qc.rows()) +
                                "x" + std::to_string(settings_.qc.cols()) + ", expected " +
                                std::to_string(d) + "x" + std::to_string(d));
  } else {
    qc_ = settings_.qc;
    // gpWhitening validates symmetry and positive definiteness.
    if (d == 2) {
      gpWhitening<2>(1.0, qc_);
    } else {
      gpWhitening<3>(1.0, qc_);
    }
  }
  std::string error;
  if (!solverOptions(settings_).IsValid(&error)) {
    throw std::invalid_argument("OptimizerSettings: invalid Ceres options: " + error);
  }
}

Trajectory TrajectoryOptimizer::initialTrajectory(const Eigen::VectorXd& start_q,
                                                  const Eigen::VectorXd& goal_q) const {
  if (start_q.size() != robot_.configurationDim()) {
    throw std::invalid_argument("TrajectoryOptimizer::initialTrajectory: start has length " +
                                std::to_string(start_q.size()) + ", robot needs " +
                                std::to_string(robot_.configurationDim()));
  }
  return straightLineTrajectory(start_q, goal_q, settings_.num_intervals, settings_.total_time_s,
                                settings_.tie_break_offset_m);
}

OptimizationResult TrajectoryOptimizer::optimize(const Trajectory& initial, int first_free) const {
  if (initial.configurationDim() != robot_.configurationDim()) {
    throw std::invalid_argument("TrajectoryOptimizer::optimize: trajectory has d = " +
                                std::to_string(initial.configurationDim()) +
                                ", robot has d = " + std::to_string(robot_.configurationDim()));
  }
  if (first_free < 1 || first_free > initial.numIntervals()) {
    throw std::invalid_argument(
        "TrajectoryOptimizer::optimize: first_free = " + std::to_string(first_free) +
        " outside [1, " + std::to_string(initial.numIntervals()) + "]");
  }
  return robot_.configurationDim() == 2 ? optimizeImpl<2>(initial, first_free)
                                        : optimizeImpl<3>(initial, first_free);
}

template <int D>
OptimizationResult TrajectoryOptimizer::optimizeImpl(const Trajectory& initial,
                                                     int first_free) const {
  const auto start_time = std::chrono::steady_clock::now();
  OptimizationResult result;
  result.trajectory = initial;  // parameter blocks live here; never resized below

  PlanReport& report = result.report;
  if (first_free >= initial.numIntervals()) {
    report.solution_usable = true;
    report.termination_type = ceres::CONVERGENCE;
    report.solver_report = "no free states (first_free = N): nothing to optimise";
  } else {
    const bool use_risk = settings_.use_risk && risk_cost_ != nullptr;
    const WindowBuilder<D> builder{world_->sdf, robot_, settings_, ConfigMatrix<D>(qc_),
                                   use_risk ? risk_cost_ : nullptr};
    ceres::Problem problem;
    const WindowTerms window = builder.build(result.trajectory, first_free, problem);

    ceres::Solver::Summary summary;
    ceres::Solve(solverOptions(settings_), &problem, &summary);
    report.solution_usable = summary.IsSolutionUsable();
    report.iterations = summary.num_successful_steps + summary.num_unsuccessful_steps;
    report.termination_type = summary.termination_type;
    report.solver_report = summary.BriefReport();
    report.initial_cost = summary.initial_cost;
    report.final_cost = summary.final_cost;
    if (!report.solution_usable) {  // keep the last good plan, in place (the terms point here)
      std::copy(initial.data().begin(), initial.data().end(), result.trajectory.state(0));
    }
    result.costs = factorCosts(window);
  }
  report.solve_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();

  if (settings_.compute_report) {
    // Only the window [first_free − 1, N]: the traversed part is history, and checking it
    // would make the per-call work grow with the number of traversed states.
    denseCheck(checker_, *world_, robot_, tail(result.trajectory, first_free - 1),
               result.trajectory.time(first_free - 1), risk_cost_.get(),
               settings_.report_max_step_m, &report);
  }
  return result;
}

PlanReport TrajectoryOptimizer::evaluatePlan(const Trajectory& trajectory) const {
  PlanReport report;
  denseCheck(checker_, *world_, robot_, trajectory, 0.0, risk_cost_.get(),
             settings_.report_max_step_m, &report);
  return report;
}

PlanReport evaluatePlan(const World& world, const RobotModel& robot, const Trajectory& trajectory,
                        const RiskCost* risk_cost, double max_step_m) {
  PlanReport report;
  denseCheck(CollisionChecker(world), world, robot, trajectory, 0.0, risk_cost, max_step_m,
             &report);
  return report;
}

}  // namespace riskplan
