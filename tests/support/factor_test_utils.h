#pragma once
// Shared helpers of the factor tests: Jacobian checks against numeric differentiation and
// against autodiff twins, and the test worlds.

#include <ceres/cost_function.h>
#include <ceres/gradient_checker.h>
#include <ceres/manifold.h>
#include <ceres/numeric_diff_options.h>
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <vector>

#include "riskplan/core/occupancy_grid.h"
#include "riskplan/core/signed_distance_field.h"

namespace riskplan::testing {

// Relative precision of analytic vs numeric Jacobians (GPMP2 checks central differences at
// 1e-6; Ceres's Ridders extrapolation here is accurate to ~1e-8 on smooth factors).
constexpr double kJacobianTolerance = 1e-6;

// ceres::GradientChecker at one point (Ridders' extrapolation). Its first step is
// 32·max(1, |x|)·ridders_relative_initial_step_size, shrinking from there; 1e-6 keeps it
// ≤ 5e-4 m for |x| ≤ 15 because the SDF is piecewise bilinear and the hinges have kinks: a
// step across a patch edge or a kink would compare against a different piece. Test points
// keep at least 1 mm from patch edges and kinks.
inline ::testing::AssertionResult jacobiansMatchNumeric(const ceres::CostFunction& cost_function,
                                                        const std::vector<const double*>& blocks,
                                                        double tolerance = kJacobianTolerance) {
  ceres::NumericDiffOptions options;
  options.ridders_relative_initial_step_size = 1e-6;
  // Ceres 2.1 has a LocalParameterization and a Manifold overload: a typed null picks one.
  const std::vector<const ceres::Manifold*>* no_manifolds = nullptr;
  ceres::GradientChecker checker(&cost_function, no_manifolds, options);
#if defined(__SANITIZE_ADDRESS__)
  // Under ASan, Eigen in this translation unit frees with its handmade aligned free
  // (EIGEN_MALLOC_ALREADY_ALIGNED is 0 with __SANITIZE_ADDRESS__) while the prebuilt libceres
  // allocated ProbeResults' matrices with plain malloc: destroying them here would read out of
  // bounds. So the results stay inside Ceres; the log is in the non-sanitized build.
  if (checker.Probe(blocks.data(), tolerance, nullptr)) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "GradientChecker failed (log: non-ASan build)";
#else
  ceres::GradientChecker::ProbeResults results;
  if (checker.Probe(blocks.data(), tolerance, &results)) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure() << results.error_log;
#endif
}

// Residuals and row-major Jacobians of a cost function at one point.
struct Evaluation {
  std::vector<double> residuals;
  std::vector<std::vector<double>> jacobians;
};

inline Evaluation evaluate(const ceres::CostFunction& cost_function,
                           const std::vector<const double*>& blocks) {
  Evaluation e;
  e.residuals.assign(cost_function.num_residuals(), 0.0);
  std::vector<double*> jacobian_ptrs;
  for (const int size : cost_function.parameter_block_sizes()) {
    e.jacobians.emplace_back(static_cast<std::size_t>(size) * cost_function.num_residuals(), 0.0);
  }
  for (auto& j : e.jacobians) jacobian_ptrs.push_back(j.data());
  EXPECT_TRUE(cost_function.Evaluate(blocks.data(), e.residuals.data(), jacobian_ptrs.data()));
  return e;
}

// Residuals and Jacobians of two cost functions agree to tolerance (analytic vs autodiff).
inline void expectSameEvaluation(const ceres::CostFunction& a, const ceres::CostFunction& b,
                                 const std::vector<const double*>& blocks, double tolerance) {
  const Evaluation ea = evaluate(a, blocks);
  const Evaluation eb = evaluate(b, blocks);
  ASSERT_EQ(ea.residuals.size(), eb.residuals.size());
  for (std::size_t i = 0; i < ea.residuals.size(); ++i) {
    EXPECT_NEAR(ea.residuals[i], eb.residuals[i], tolerance) << "residual " << i;
  }
  ASSERT_EQ(ea.jacobians.size(), eb.jacobians.size());
  for (std::size_t k = 0; k < ea.jacobians.size(); ++k) {
    for (std::size_t i = 0; i < ea.jacobians[k].size(); ++i) {
      EXPECT_NEAR(ea.jacobians[k][i], eb.jacobians[k][i], tolerance)
          << "block " << k << " entry " << i;
    }
  }
}

// The reference world: 10 m × 10 m at 0.05 m cells, origin (0, 0), one circle r = 1.5 m at
// (5, 5).
inline OccupancyGrid referenceOccupancy() {
  ObstacleSet obstacles;
  obstacles.circles.push_back(CircleObstacle{Eigen::Vector2d(5.0, 5.0), 1.5});
  return rasterize(obstacles, Eigen::Vector2d::Zero(), 0.05, 200, 200);
}

}  // namespace riskplan::testing
