#include "riskplan/optim/trajectory_optimizer.h"
#include "riskplan/core/format.h"

#include <ceres/problem.h>
#include <ceres/solver.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "riskplan/factors/gp_motion_model.h"
#include "window_problem.h"

namespace riskplan {
namespace {

void requirePositive(double value, const char* name) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(std::string("OptimizerSettings.") + name + " = " +
                                formatNumber(value) + " must be positive and finite");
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
        "OptimizerSettings.obstacle_epsilon_m = " + formatNumber(s.obstacle_epsilon_m) +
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
        "OptimizerSettings.report_max_step_m = " + formatNumber(s.report_max_step_m) +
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

// States [first, N] of a trajectory as a trajectory of their own (times shift by t_first).
Trajectory tail(const Trajectory& trajectory, int first) {
  if (first == 0) return trajectory;
  Trajectory out(trajectory.configurationDim(), trajectory.numIntervals() - first, trajectory.dt());
  std::copy(trajectory.data().begin() + static_cast<std::ptrdiff_t>(first) * trajectory.stateDim(),
            trajectory.data().end(), out.state(0));
  return out;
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

OptimizationResult TrajectoryOptimizer::optimize(const Trajectory& initial, int first_free,
                                                 double time_limit_s) const {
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
  if (!(time_limit_s >= 0.0)) {
    throw std::invalid_argument("TrajectoryOptimizer::optimize: time_limit_s = " +
                                formatNumber(time_limit_s) + " must be non-negative");
  }
  return robot_.configurationDim() == 2 ? optimizeImpl<2>(initial, first_free, time_limit_s)
                                        : optimizeImpl<3>(initial, first_free, time_limit_s);
}

template <int D>
OptimizationResult TrajectoryOptimizer::optimizeImpl(const Trajectory& initial, int first_free,
                                                     double time_limit_s) const {
  const auto start_time = std::chrono::steady_clock::now();
  OptimizationResult result;
  result.trajectory = initial;  // parameter blocks live here; never resized below

  SolverSummary& report = result.solver;
  if (first_free >= initial.numIntervals()) {
    report.solution_usable = true;
    report.termination_type = ceres::CONVERGENCE;
    report.solver_report = "no free states (first_free = N): nothing to optimise";
  } else {
    const bool use_risk = settings_.use_risk && risk_cost_ != nullptr;
    const window_problem::WindowBuilder<D> builder{world_->sdf, robot_, settings_, ConfigMatrix<D>(qc_),
                                   use_risk ? risk_cost_ : nullptr};
    // The batch is the problem's evaluation callback, so it must outlive the problem.
    std::unique_ptr<RiskBatch> batch;
    ceres::Problem::Options problem_options;
    if (use_risk && settings_.batch_risk_evaluations) {
      batch = std::make_unique<RiskBatch>(risk_cost_, D);
      problem_options.evaluation_callback = batch.get();
    }
    ceres::Problem problem(problem_options);
    const window_problem::WindowTerms window =
        builder.build(result.trajectory, first_free, problem, batch.get());

    ceres::Solver::Summary summary;
    ceres::Solver::Options options = solverOptions(settings_);
    options.max_solver_time_in_seconds = std::min(options.max_solver_time_in_seconds, time_limit_s);
    ceres::Solve(options, &problem, &summary);
    report.solution_usable = summary.IsSolutionUsable();
    report.iterations = summary.num_successful_steps + summary.num_unsuccessful_steps;
    report.termination_type = summary.termination_type;
    report.solver_report = summary.BriefReport();
    report.initial_cost = summary.initial_cost;
    report.final_cost = summary.final_cost;
    if (!report.solution_usable) {  // keep the last good plan, in place (the terms point here)
      std::copy(initial.data().begin(), initial.data().end(), result.trajectory.state(0));
    }
    result.costs = window_problem::factorCosts(window);
  }
  report.solve_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();

  if (settings_.compute_report) {
    // Only the window [first_free − 1, N]: the traversed part is history, and checking it
    // would make the per-call work grow with the number of traversed states.
    result.check = denseCheck(checker_, *world_, robot_, tail(result.trajectory, first_free - 1),
                              result.trajectory.time(first_free - 1), risk_cost_.get(),
                              settings_.report_max_step_m);
  }
  return result;
}

DenseCheck TrajectoryOptimizer::evaluatePlan(const Trajectory& trajectory) const {
  return denseCheck(checker_, *world_, robot_, trajectory, 0.0, risk_cost_.get(),
                    settings_.report_max_step_m);
}

}  // namespace riskplan
