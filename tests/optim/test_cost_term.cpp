// The user cost-term extension point (riskplan/optim/cost_term.h): a term is added to every
// window, at every replan, only on the free window; its cost is reported as FactorCosts::user;
// the GP-interpolation plumbing's Jacobians match numeric differentiation; bad shapes and
// indices are exceptions, not Ceres aborts; ScenarioOverrides carries terms into a scenario.

#include <ceres/loss_function.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "factor_test_utils.h"
#include "riskplan/core/occupancy_grid.h"
#include "riskplan/scenario/scenario.h"
#include "riskplan/factors/interpolated_cost.h"
#include "riskplan/optim/cost_term.h"
#include "riskplan/optim/igpmp2_planner.h"
#include "riskplan/optim/trajectory_optimizer.h"
#include "riskplan/scenario/scenario_runner.h"

namespace riskplan {
namespace {

using testing::jacobiansMatchNumeric;

constexpr double kCostTolerance = 1e-9;  // relative, FactorCosts vs Ceres' final cost
constexpr double kInterpolationTolerance = 1e-12;

// r = max(0, R − |p − c|)/σ on the configuration q (block d; p = q[0:2]). Analytic Jacobian
// −(p − c)ᵀ/(|p − c| σ) inside the disc; the centre itself (where it is undefined) gets 0.
class KeepClearHinge final : public ceres::CostFunction {
 public:
  KeepClearHinge(int d, Eigen::Vector2d centre, double radius_m, double sigma_m)
      : d_(d), centre_(std::move(centre)), radius_m_(radius_m), sigma_m_(sigma_m) {
    set_num_residuals(1);
    mutable_parameter_block_sizes()->assign(1, d);
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const Eigen::Vector2d offset = Eigen::Vector2d(parameters[0][0], parameters[0][1]) - centre_;
    const double distance = offset.norm();
    const bool inside = distance < radius_m_;
    residuals[0] = inside ? (radius_m_ - distance) / sigma_m_ : 0.0;
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      std::fill_n(jacobians[0], d_, 0.0);
      if (inside && distance > 0.0) {
        jacobians[0][0] = -offset.x() / (distance * sigma_m_);
        jacobians[0][1] = -offset.y() / (distance * sigma_m_);
      }
    }
    return true;
  }

 private:
  int d_;
  Eigen::Vector2d centre_;
  double radius_m_;
  double sigma_m_;
};

// A smooth two-residual cost on the full state x (block 2d), coupling q and q̇, so that every
// block of Λ and Ψ enters the chain rule:  r0 = p·v,  r1 = sin(x) ẏ².
class SmoothStateCost final : public ceres::CostFunction {
 public:
  explicit SmoothStateCost(int d) : d_(d) {
    set_num_residuals(2);
    mutable_parameter_block_sizes()->assign(1, 2 * d);
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const double* x = parameters[0];
    const int d = d_;
    residuals[0] = x[0] * x[d] + x[1] * x[d + 1];
    residuals[1] = std::sin(x[0]) * x[d + 1] * x[d + 1];
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      double* j = jacobians[0];
      std::fill_n(j, 2 * 2 * d, 0.0);
      j[0] = x[d];
      j[1] = x[d + 1];
      j[d] = x[0];
      j[d + 1] = x[1];
      double* j1 = j + 2 * d;
      j1[0] = std::cos(x[0]) * x[d + 1] * x[d + 1];
      j1[d + 1] = 2.0 * std::sin(x[0]) * x[d + 1];
    }
    return true;
  }

 private:
  int d_;
};

// Keep clear of (5, 5) by 1 m at the obstacle checks' points.
class KeepClearTerm final : public PointwiseCostTerm {
 public:
  std::unique_ptr<ceres::CostFunction> makeCost(const CostPoint& point) const override {
    return std::make_unique<KeepClearHinge>(point.configuration_dim, Eigen::Vector2d(5.0, 5.0), 1.0,
                                            0.05);
  }
};

// Records every window it is given (single-threaded tests only: it mutates itself), checks
// that the context refuses what is not free, and adds the keep-clear term.
class RecordingTerm final : public CostTerm {
 public:
  struct Call {
    int held = -1;
    int first_free = -1;
    int last_free = -1;
    bool refused_before_window = false;
    bool refused_held_state_cost = false;
    bool refused_goal_state_cost = false;
    int added = 0;
  };

  void addResiduals(CostTermContext& context) const override {
    Call call;
    call.held = context.heldIndex();
    call.first_free = context.firstFree();
    call.last_free = context.lastFree();
    auto hinge = [&] {
      return std::make_unique<KeepClearHinge>(context.configurationDim(), Eigen::Vector2d(5, 5),
                                              1.0, 0.05);
    };
    if (call.held > 0) {
      try {
        context.state(call.held - 1);
      } catch (const std::out_of_range&) {
        call.refused_before_window = true;
      }
    } else {
      call.refused_before_window = true;  // nothing before the window
    }
    try {
      context.addStateCost(call.held, hinge());
    } catch (const std::invalid_argument&) {
      call.refused_held_state_cost = true;
    }
    try {
      context.addStateCost(context.numIntervals(), hinge());
    } catch (const std::invalid_argument&) {
      call.refused_goal_state_cost = true;
    }
    KeepClearTerm().addResiduals(context);
    call.added = context.numAdded();
    calls_.push_back(call);
  }

  const std::vector<Call>& calls() const { return calls_; }

 private:
  mutable std::vector<Call> calls_;
};

std::shared_ptr<const World> emptyWorld() {
  return std::make_shared<const World>(
      makeWorld(OccupancyGrid(Eigen::Vector2d::Zero(), 0.05, 200, 200)));
}

RobotModel pointRobot() { return RobotModel(RobotType::kPoint, {BodySphere{0.2, {0, 0}}}); }

RobotState stateAt(const Trajectory& plan, int i) {
  const int d = plan.configurationDim();
  return {plan.time(i), plan.x(i).head(d), plan.x(i).tail(d)};
}

double minDistanceTo(const Trajectory& trajectory, const Eigen::Vector2d& point) {
  const Trajectory dense = densify(trajectory, 20);
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < dense.numStates(); ++i) {
    best = std::min(best, (Eigen::Vector2d(dense.q(i).head<2>()) - point).norm());
  }
  return best;
}

TEST(CostTerm, IsAddedAtEveryReplanOnlyOnTheFreeWindowAndHeldStatesStayBitIdentical) {
  auto term = std::make_shared<RecordingTerm>();
  IncrementalPlannerSettings settings;
  settings.optimizer.num_intervals = 30;
  settings.optimizer.total_time_s = 10.0;
  settings.optimizer.user_terms.push_back(term);
  IncrementalGpmp2Planner planner(emptyWorld(), pointRobot(), settings, nullptr,
                                  Eigen::Vector2d(9, 9));
  ASSERT_TRUE(planner.start({0.0, Eigen::Vector2d(1, 1), Eigen::Vector2d::Zero()}).plan_usable);
  EXPECT_GT(planner.lastResult().costs.user, 0.0);

  constexpr int kSteps = 8;
  const int m = settings.optimizer.interpolation_points;
  const int n = settings.optimizer.num_intervals;
  std::vector<std::vector<double>> held;
  for (int k = 1; k <= kSteps; ++k) {
    RobotState executed = stateAt(planner.trajectory(), k);
    executed.q[0] += 0.01 * std::sin(k);  // never exactly on the plan
    const PlanUpdate update = planner.update(executed);
    ASSERT_TRUE(update.plan_usable) << update.note;
    held.push_back({executed.q[0], executed.q[1], executed.q_dot[0], executed.q_dot[1]});
    for (int i = 1; i <= k; ++i) {
      ASSERT_EQ(std::memcmp(planner.trajectory().state(i), held[i - 1].data(), 4 * sizeof(double)),
                0)
          << "held state " << i << " changed at step " << k;
    }
  }

  // One call per solve: the batch start plan and each replan, in order, each on its window.
  const std::vector<RecordingTerm::Call>& calls = term->calls();
  ASSERT_EQ(static_cast<int>(calls.size()), kSteps + 1);
  for (int k = 0; k <= kSteps; ++k) {
    const RecordingTerm::Call& call = calls[static_cast<std::size_t>(k)];
    EXPECT_EQ(call.held, k) << "call " << k;
    EXPECT_EQ(call.first_free, k + 1);
    EXPECT_EQ(call.last_free, n - 1);
    EXPECT_TRUE(call.refused_before_window) << "call " << k;
    EXPECT_TRUE(call.refused_held_state_cost) << "call " << k;
    EXPECT_TRUE(call.refused_goal_state_cost) << "call " << k;
    // Interpolated points of intervals [k, N − 1] and the free support states [k + 1, N − 1].
    EXPECT_EQ(call.added, (n - k) * m + (n - k - 1)) << "call " << k;
  }
}

TEST(CostTerm, ItsCostIsReportedAsUserAndChangesThePlan) {
  OptimizerSettings settings;
  settings.num_intervals = 30;
  TrajectoryOptimizer plain(emptyWorld(), pointRobot(), settings);
  settings.user_terms.push_back(std::make_shared<KeepClearTerm>());
  TrajectoryOptimizer with_term(emptyWorld(), pointRobot(), settings);

  const Trajectory initial = plain.initialTrajectory(Eigen::Vector2d(1, 1), Eigen::Vector2d(9, 9));
  const OptimizationResult a = plain.optimize(initial);
  const OptimizationResult b = with_term.optimize(initial);
  ASSERT_TRUE(a.solver.solution_usable);
  ASSERT_TRUE(b.solver.solution_usable);
  EXPECT_EQ(a.costs.user, 0.0);
  EXPECT_GT(b.costs.user, 0.0);
  EXPECT_NEAR(b.costs.total, b.solver.final_cost, kCostTolerance * b.solver.final_cost);
  // The straight line runs through (5, 5); the term pushes the plan out to (almost) 1 m.
  constexpr double kSoftHingeSlack = 0.05;  // m: the hinge is a soft penalty (σ = 0.05 m)
  EXPECT_LT(minDistanceTo(a.trajectory, Eigen::Vector2d(5, 5)), 0.1);
  EXPECT_GT(minDistanceTo(b.trajectory, Eigen::Vector2d(5, 5)), 1.0 - kSoftHingeSlack);
}

// A loss on a user block: the breakdown reports ½ρ(‖r‖²), as Ceres minimises. A wide, weak
// hinge under a Cauchy loss, so that the optimum stays inside it and the loss is active.
class LossyKeepClearTerm final : public PointwiseCostTerm {
 public:
  std::unique_ptr<ceres::CostFunction> makeCost(const CostPoint& /*point*/) const override {
    return std::make_unique<KeepClearHinge>(2, Eigen::Vector2d(5.0, 5.0), 3.0, 0.5);
  }
  std::unique_ptr<ceres::LossFunction> makeLoss(const CostPoint& /*point*/) const override {
    return std::make_unique<ceres::CauchyLoss>(1.0);
  }
};

TEST(CostTerm, LossFunctionsEnterTheReportedCostAsInTheSolve) {
  OptimizerSettings settings;
  settings.num_intervals = 30;
  settings.user_terms.push_back(std::make_shared<LossyKeepClearTerm>());
  const TrajectoryOptimizer optimizer(emptyWorld(), pointRobot(), settings);
  const OptimizationResult result =
      optimizer.optimize(optimizer.initialTrajectory(Eigen::Vector2d(1, 1), Eigen::Vector2d(9, 9)));
  ASSERT_TRUE(result.solver.solution_usable);
  ASSERT_LT(minDistanceTo(result.trajectory, Eigen::Vector2d(5, 5)), 3.0);  // loss active
  EXPECT_GT(result.costs.user, 0.0);
  EXPECT_NEAR(result.costs.total, result.solver.final_cost,
              kCostTolerance * result.solver.final_cost);
}

// x_i, x_{i+1} for d = 2 or 3, away from the hinge's kink and the disc's centre.
std::pair<std::vector<double>, std::vector<double>> intervalStates(int d) {
  if (d == 2) return {{4.3, 4.6, 0.7, 0.4}, {4.8, 5.3, 0.5, 0.9}};
  return {{4.3, 4.6, 0.3, 0.7, 0.4, -0.2}, {4.8, 5.3, 0.5, 0.5, 0.9, 0.1}};
}

TEST(InterpolatedCost, JacobiansMatchNumericForConfigurationAndStateCosts) {
  constexpr double kDt = 0.4;
  for (int d : {2, 3}) {
    const auto [x_i, x_next] = intervalStates(d);
    for (double tau : {0.0, 0.05, 0.2, 0.33, kDt}) {
      const InterpolatedCost on_q(
          std::make_unique<KeepClearHinge>(d, Eigen::Vector2d(5, 5), 1.0, 0.05), d, kDt, tau);
      EXPECT_TRUE(jacobiansMatchNumeric(on_q, {x_i.data(), x_next.data()}))
          << "q cost, d = " << d << ", tau = " << tau;
      const InterpolatedCost on_x(std::make_unique<SmoothStateCost>(d), d, kDt, tau);
      EXPECT_TRUE(jacobiansMatchNumeric(on_x, {x_i.data(), x_next.data()}))
          << "x cost, d = " << d << ", tau = " << tau;
    }
    const ConfigurationCost at_support(
        std::make_unique<KeepClearHinge>(d, Eigen::Vector2d(5, 5), 1.0, 0.05), d);
    EXPECT_TRUE(jacobiansMatchNumeric(at_support, {x_i.data()})) << "d = " << d;
  }
}

TEST(InterpolatedCost, EvaluatesTheInnerCostAtTheGpInterpolatedState) {
  constexpr double kDt = 0.4;
  constexpr double kTau = 0.13;
  const int d = 3;
  const auto [x_i, x_next] = intervalStates(d);
  Trajectory two(d, 1, kDt);
  two.setState(0, Eigen::Map<const Eigen::VectorXd>(x_i.data(), 2 * d));
  two.setState(1, Eigen::Map<const Eigen::VectorXd>(x_next.data(), 2 * d));
  const Eigen::VectorXd x_tau = two.interpolate(kTau);

  const InterpolatedCost lifted(std::make_unique<SmoothStateCost>(d), d, kDt, kTau);
  const SmoothStateCost direct(d);
  double lifted_r[2];
  double direct_r[2];
  const double* lifted_blocks[2] = {x_i.data(), x_next.data()};
  const double* direct_blocks[1] = {x_tau.data()};
  ASSERT_TRUE(lifted.Evaluate(lifted_blocks, lifted_r, nullptr));
  ASSERT_TRUE(direct.Evaluate(direct_blocks, direct_r, nullptr));
  EXPECT_NEAR(lifted_r[0], direct_r[0], kInterpolationTolerance);
  EXPECT_NEAR(lifted_r[1], direct_r[1], kInterpolationTolerance);
}

TEST(InterpolatedCost, RejectsInnerCostsOfTheWrongShape) {
  EXPECT_THROW(InterpolatedCost(nullptr, 2, 0.4, 0.1), std::invalid_argument);
  EXPECT_THROW(InterpolatedCost(std::make_unique<SmoothStateCost>(3), 2, 0.4, 0.1),
               std::invalid_argument);  // 6 values for d = 2
  EXPECT_THROW(InterpolatedCost(std::make_unique<SmoothStateCost>(2), 2, 0.4, 0.5),
               std::invalid_argument);  // τ > Δ
  EXPECT_THROW(ConfigurationCost(std::make_unique<SmoothStateCost>(2), 2),
               std::invalid_argument);  // a state cost is not a configuration cost
}

// Adds whatever the test puts in, to check the context's shape checks.
class BadShapeTerm final : public CostTerm {
 public:
  void addResiduals(CostTermContext& context) const override {
    // A pair cost given as a state cost: Ceres would abort on the size mismatch.
    context.addIntervalCost(context.firstFree(), std::make_unique<SmoothStateCost>(2));
  }
};

TEST(CostTerm, MismatchedBlocksAndNullTermsAreInvalidArguments) {
  OptimizerSettings settings;
  settings.num_intervals = 10;
  settings.user_terms.push_back(std::make_shared<BadShapeTerm>());
  const TrajectoryOptimizer optimizer(emptyWorld(), pointRobot(), settings);
  const Trajectory initial =
      optimizer.initialTrajectory(Eigen::Vector2d(1, 1), Eigen::Vector2d(9, 9));
  EXPECT_THROW(optimizer.optimize(initial), std::invalid_argument);

  OptimizerSettings with_null;
  with_null.user_terms.push_back(nullptr);
  EXPECT_THROW(TrajectoryOptimizer(emptyWorld(), pointRobot(), with_null), std::invalid_argument);
}

// Counts its windows (atomically: the term contract allows sharing across threads).
class CountingTerm final : public CostTerm {
 public:
  void addResiduals(CostTermContext& context) const override {
    ++calls_;
    KeepClearTerm().addResiduals(context);
  }
  int calls() const { return calls_.load(); }

 private:
  mutable std::atomic<int> calls_{0};
};

TEST(CostTerm, ScenarioOverridesCarryTermsIntoAScenarioRun) {
  Scenario scenario =
      loadScenario(std::string(RISKPLAN_SOURCE_DIR) + "/data/scenarios/source_on_line.yaml");
  scenario.planner.igpmp2.intervals = 20;  // short: the count is what matters
  scenario.outputs.animation = false;
  auto term = std::make_shared<CountingTerm>();
  ScenarioOverrides overrides;
  overrides.user_terms.push_back(term);
  const EpisodeResult result = runScenario(scenario, overrides);
  int solves = 0;
  for (const StepRecord& r : result.steps) solves += r.update.replanned ? 1 : 0;
  EXPECT_GT(solves, 1);
  // Added to every window: at least once per step that solved (a step that repaired or
  // re-timed its horizon solves more than once), and never without a solve.
  EXPECT_GE(term->calls(), solves - 1);
  EXPECT_LE(term->calls(), 16 * solves);

  Scenario bitstar =
      loadScenario(std::string(RISKPLAN_SOURCE_DIR) + "/data/scenarios/experiment1_bitstar.yaml");
  EXPECT_THROW(setupScenario(bitstar, overrides), std::invalid_argument);
}

}  // namespace
}  // namespace riskplan
