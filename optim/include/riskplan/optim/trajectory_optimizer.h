#pragma once
// Batch GPMP2-style trajectory optimisation on Ceres, with the paper's risk factor, and the
// independent dense check after each solve (docs/math.md#gp-prior to #held-states, #risk-factor,
// #reference-problem).

#include <ceres/types.h>

#include <Eigen/Core>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "riskplan/core/collision_checker.h"
#include "riskplan/core/robot_model.h"
#include "riskplan/core/world.h"
#include "riskplan/gp/risk_cost.h"
#include "riskplan/optim/cost_term.h"
#include "riskplan/optim/dense_check.h"
#include "riskplan/optim/trajectory.h"

namespace riskplan {

struct OptimizerSettings {
  // Trajectory shape, used by TrajectoryOptimizer::initialTrajectory only; optimize() takes N
  // and Δ from the trajectory it is given. 50 intervals (51 support states): every scenario
  // and campaign in docs/results.md was measured with it.
  int num_intervals = 50;      // N
  double total_time_s = 10.0;  // T, s

  // GP prior power-spectral density Qc (d×d, SPD); empty means the identity.
  Eigen::MatrixXd qc;

  // Obstacles: residual max(0, ε + ρ − d)/σ_obs per body sphere at every support state and at
  // interpolation_points evenly spaced interior times per interval (GPMP2's check_inter).
  double obstacle_sigma = 0.1;      // σ_obs, m
  double obstacle_epsilon_m = 0.3;  // ε, m (GPMP2 default 0.2; the reference problem uses 0.3)
  int interpolation_points = 5;     // M ≥ 0

  // Risk: residual (f − 1)/σ_risk at the same points as the obstacle checks. Only used when
  // the optimiser was given a RiskCost.
  bool use_risk = true;
  // 0.1: every closed-loop result in docs/results.md ran with it (scenario default); 0.05 was
  // the optimiser's own default before, never measured in the closed loop (docs/results.md,
  // "σ_risk").
  double risk_sigma = 0.1;  // σ_risk, dimensionless
  bool risk_at_interpolated_points = true;
  // Evaluate all risk factors of a solve together, one multi-right-hand-side GP solve per
  // Ceres evaluation (factors/risk_batch.h, docs/math.md#risk-batch). Off: each factor solves
  // alone (the same values up to rounding; kept for the benchmark's comparison).
  bool batch_risk_evaluations = true;

  // Car only: (ẏ cos θ − ẋ sin θ)/σ_nh at every free support state. 1e-2 rather than the
  // reference's 1e-3 by measurement on the reference problem (bench_batch_planner): the same
  // plan (slip 0.0244 vs 0.0243 rad at dense points, equal prior cost to 4 digits) in 23
  // instead of 67 LM iterations; the stiffer penalty only slows Gauss–Newton down.
  double nonholonomic_sigma = 1e-2;  // σ_nh, m/s
  // Car only: the turn-rate hinge max(0, |θ̇| − ω_max)/σ_ω at every free support state; no
  // limit when absent.
  std::optional<double> max_turn_rate_radps;
  double turn_rate_sigma = 0.1;  // σ_ω, rad/s
  // Car only: the nonholonomic and turn-rate residuals also at the interpolation points of
  // every interval, where the plan check tests them on the dense reference. At the support
  // states alone the GP interpolation between them slipped: 0.36–0.57 rad off the direction
  // of travel 0.1 s after the held state, and the check refused such replans (a junction_car
  // run: 16 refusals, 4 stops, 0 with the residuals here).
  bool kinematics_at_interpolated_points = true;

  // Optional planar speed limit: max(0, |v| − v_max)/σ_v at every free support state.
  std::optional<double> max_speed_mps;
  double speed_sigma = 0.1;  // σ_v, m/s (the value the scenarios and campaigns ran with)

  // initialTrajectory bends the straight line by this much (m, sin profile, to the line's
  // left) so that the reference problem, whose line runs through the obstacle's centre where
  // the sideways SDF gradient vanishes, does not start on the saddle. Deterministic; 0 = off.
  double tie_break_offset_m = 0.01;

  // Ceres, Levenberg–Marquardt. SPARSE_NORMAL_CHOLESKY (SuiteSparse) by measurement
  // (bench_batch_planner, reference problem, CPU time): point 2.0 ms vs 44 ms with DENSE_QR,
  // car 5.5 ms vs 460 ms; the Jacobian is block-banded, DENSE_QR ignores that. One thread:
  // 2 threads are slower at this size (2.1 ms CPU, 4.3 ms wall for the point robot).
  ceres::LinearSolverType linear_solver = ceres::SPARSE_NORMAL_CHOLESKY;
  int max_iterations = 100;
  double function_tolerance = 1e-6;
  double gradient_tolerance = 1e-10;
  double parameter_tolerance = 1e-8;
  double max_solver_time_s = 1e6;
  int num_threads = 1;
  bool log_progress = false;  // Ceres' per-iteration table on stdout (tuning aid)

  // User-defined cost terms (riskplan/optim/cost_term.h), added to every window after the
  // built-in factors; their cost is FactorCosts::user. Shared, never null (checked).
  std::vector<std::shared_ptr<const CostTerm>> user_terms;

  // Run the independent dense check after every solve (off in timing loops).
  bool compute_report = true;
  // Spacing of the dense check, m; 0 means half the occupancy grid's resolution.
  double report_max_step_m = 0.0;
};

// ½‖r‖² summed per factor kind over the window's residual blocks, evaluated at the returned
// trajectory (½ρ(‖r‖²) for user blocks with a loss), so total equals Ceres' final cost.
struct FactorCosts {
  double prior = 0.0;
  double obstacle = 0.0;  // support and interpolated checks
  double risk = 0.0;      // support and interpolated checks
  double nonholonomic = 0.0;
  double velocity = 0.0;
  double user = 0.0;  // every OptimizerSettings::user_terms block
  double total = 0.0;
};

// What Ceres said about one window solve.
struct SolverSummary {
  bool solution_usable = false;  // ceres::Solver::Summary::IsSolutionUsable()
  int iterations = 0;            // LM iterations (successful + unsuccessful steps)
  double solve_time_s = 0.0;     // problem construction + Solve + cost breakdown, wall clock
  ceres::TerminationType termination_type = ceres::FAILURE;
  std::string solver_report;  // Summary::BriefReport() (or why nothing was solved)
  double initial_cost = 0.0;
  double final_cost = 0.0;
};

struct OptimizationResult {
  // The optimised trajectory; the input when the solution is not usable (the last good plan).
  Trajectory trajectory;
  FactorCosts costs;
  SolverSummary solver;
  DenseCheck check;  // evaluated only with settings.compute_report
};

// Optimises a Trajectory of support states with the factors of riskplan/factors:
//   GP prior on every interval, obstacle hinge at support and interpolated points, risk (if a
//   RiskCost is given and settings.use_risk), nonholonomic (car), speed limit (optional), and
//   the user's settings.user_terms (cost_term.h states their contract).
// States [0, first_free) are traversed and held: only the last of them, first_free − 1,
// enters the ceres::Problem (as a constant block, to anchor the first free interval); the
// earlier ones are not in the problem at all, so the work per call does not grow with the
// number of traversed states. The goal state (index N) is a constant block too.
// The World and RiskCost are shared (the RiskCost sees GP updates between solves).
class TrajectoryOptimizer {
 public:
  // Throws std::invalid_argument for a null world, a Qc of the wrong size or not SPD, a null
  // user term, or settings out of range (each message names the setting).
  TrajectoryOptimizer(std::shared_ptr<const World> world, RobotModel robot,
                      OptimizerSettings settings = {},
                      std::shared_ptr<const RiskCost> risk_cost = nullptr);

  // straightLineTrajectory(start, goal, settings.num_intervals, settings.total_time_s,
  // settings.tie_break_offset_m).
  Trajectory initialTrajectory(const Eigen::VectorXd& start_q, const Eigen::VectorXd& goal_q) const;

  // Optimises a copy of initial with states [0, first_free) and the goal held bit-identical.
  // first_free ∈ [1, N]; with first_free = N nothing is free and initial is returned as is.
  // Throws std::invalid_argument for a trajectory of the wrong dimension or a bad first_free;
  // exceptions thrown by a user term propagate.
  // time_limit_s caps this solve's wall-clock time below settings().max_solver_time_s; when it
  // binds, Ceres stops with NO_CONVERGENCE and the best iterate so far (LM only ever accepts a
  // lower cost), which is usable: the caller's checks decide (IncrementalPlannerSettings::
  // replan_budget_s).
  OptimizationResult optimize(const Trajectory& initial, int first_free = 1,
                              double time_limit_s = std::numeric_limits<double>::infinity()) const;

  // The independent dense check (dense_check.h) of any trajectory, with this world's checker.
  DenseCheck evaluatePlan(const Trajectory& trajectory) const;

  // Replaces (or, with nullptr, removes) the risk cost used by later solves.
  void setRiskCost(std::shared_ptr<const RiskCost> risk_cost) { risk_cost_ = std::move(risk_cost); }

  const World& world() const { return *world_; }
  const RobotModel& robot() const { return robot_; }
  const OptimizerSettings& settings() const { return settings_; }
  const std::shared_ptr<const RiskCost>& riskCost() const { return risk_cost_; }

 private:
  template <int D>
  OptimizationResult optimizeImpl(const Trajectory& initial, int first_free,
                                  double time_limit_s) const;

  std::shared_ptr<const World> world_;
  RobotModel robot_;
  OptimizerSettings settings_;
  std::shared_ptr<const RiskCost> risk_cost_;
  Eigen::MatrixXd qc_;        // resolved Qc (d×d)
  CollisionChecker checker_;  // per-world index, built once
};

}  // namespace riskplan
