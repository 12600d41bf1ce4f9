// NonholonomicFactor, VelocityLimitFactor and YawRateLimitFactor.

#include <ceres/autodiff_cost_function.h>
#include <ceres/sized_cost_function.h>
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "factor_test_utils.h"
#include "riskplan/factors/nonholonomic_factor.h"
#include "riskplan/factors/velocity_limit_factor.h"
#include "riskplan/factors/yaw_rate_limit_factor.h"

namespace riskplan {
namespace {

using testing::evaluate;
using testing::jacobiansMatchNumeric;

constexpr double kTolerance = 1e-12;
constexpr double kTwinTolerance = 1e-9;
constexpr double kSigmaNh = 1e-3;
constexpr double kPi = 3.14159265358979323846;

struct NonholonomicFunctor {
  double inv_sigma;
  template <typename T>
  bool operator()(const T* x, T* r) const {
    r[0] = inv_sigma * NonholonomicFactor::lateralVelocity(x);
    return true;
  }
};

template <int D>
struct VelocityLimitFunctor {
  double max_speed;
  double inv_sigma;
  template <typename T>
  bool operator()(const T* x, T* r) const {
    r[0] = VelocityLimitFactor<D>::excessSpeed(x, max_speed, inv_sigma);
    return true;
  }
};

struct YawRateLimitFunctor {
  double max_rate;
  double inv_sigma;
  template <typename T>
  bool operator()(const T* x, T* r) const {
    r[0] = YawRateLimitFactor::excessTurnRate(x, max_rate, inv_sigma);
    return true;
  }
};

// The Jacobian check can fail: a factor whose ∂e/∂θ drops the ẏ sin θ term is caught.
class WrongNonholonomic final : public ceres::SizedCostFunction<1, 6> {
 public:
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const double* x = parameters[0];
    residuals[0] = NonholonomicFactor::lateralVelocity(x);
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      double* j = jacobians[0];
      j[0] = j[1] = j[5] = 0.0;
      j[2] = -x[3] * std::cos(x[2]);  // missing −ẏ sin θ
      j[3] = -std::sin(x[2]);
      j[4] = std::cos(x[2]);
    }
    return true;
  }
};

TEST(JacobianCheck, DetectsAWrongJacobian) {
  const WrongNonholonomic wrong;
  const double x[6] = {0.0, 0.0, 0.7, 0.5, 0.8, 0.0};
  EXPECT_FALSE(jacobiansMatchNumeric(wrong, {x}));
  const NonholonomicFactor right(1.0);
  EXPECT_TRUE(jacobiansMatchNumeric(right, {x}));
}

TEST(NonholonomicFactor, ZeroWhenMovingAlongHeadingEitherWay) {
  const NonholonomicFactor factor(kSigmaNh);
  for (const double theta : {0.0, 0.7, kPi - 1e-3, -kPi + 1e-3, 3.0 * kPi + 0.2}) {
    for (const double speed : {1.3, -0.6, 0.0}) {
      const double x[6] = {1.0, 2.0, theta, speed * std::cos(theta), speed * std::sin(theta), 0.4};
      EXPECT_NEAR(evaluate(factor, {x}).residuals[0], 0.0, 1e-12 / kSigmaNh) << theta;
    }
  }
  // Pure sideways motion: e = |v|.
  const double theta = 0.3;
  const double x[6] = {0.0, 0.0, theta, -0.5 * std::sin(theta), 0.5 * std::cos(theta), 0.0};
  EXPECT_NEAR(evaluate(factor, {x}).residuals[0], 0.5 / kSigmaNh, 1e-9);
}

TEST(NonholonomicFactor, JacobiansMatchNumericAndAutodiff) {
  const NonholonomicFactor factor(kSigmaNh);
  ceres::AutoDiffCostFunction<NonholonomicFunctor, 1, 6> twin(
      new NonholonomicFunctor{1.0 / kSigmaNh});
  for (const double theta : {0.0, 0.7, kPi - 1e-3, -kPi + 1e-3, kPi, 3.0 * kPi + 0.2}) {
    for (const auto& v : std::vector<std::vector<double>>{{1.2, 0.3}, {-0.4, 0.9}, {0.0, 0.0}}) {
      const double x[6] = {3.0, -1.0, theta, v[0], v[1], 0.25};
      EXPECT_TRUE(jacobiansMatchNumeric(factor, {x})) << theta;
      testing::expectSameEvaluation(factor, twin, {x}, kTwinTolerance / kSigmaNh);
    }
  }
  EXPECT_THROW(NonholonomicFactor(0.0), std::invalid_argument);
}

TEST(VelocityLimitFactor, HingeAboveTheLimitOnly) {
  const VelocityLimitFactor<2> factor(1.0, 0.1);
  const double fast[4] = {0.0, 0.0, 1.2, 1.6};  // |v| = 2
  const double slow[4] = {0.0, 0.0, 0.6, -0.7};
  const double still[4] = {0.0, 0.0, 0.0, 0.0};
  EXPECT_NEAR(evaluate(factor, {fast}).residuals[0], (2.0 - 1.0) / 0.1, kTolerance);
  EXPECT_EQ(evaluate(factor, {slow}).residuals[0], 0.0);
  // |v| = 0: no division by zero, zero residual and Jacobian.
  const testing::Evaluation e = evaluate(factor, {still});
  EXPECT_EQ(e.residuals[0], 0.0);
  for (double j : e.jacobians[0]) EXPECT_EQ(j, 0.0);
  // The car's θ̇ is not limited.
  const VelocityLimitFactor<3> car(1.0, 0.1);
  const double spinning[6] = {0.0, 0.0, 0.0, 0.3, 0.4, 25.0};
  EXPECT_EQ(evaluate(car, {spinning}).residuals[0], 0.0);
}

TEST(VelocityLimitFactor, JacobiansMatchNumericAndAutodiff) {
  const VelocityLimitFactor<2> point(1.0, 0.1);
  const VelocityLimitFactor<3> car(1.5, 0.05);
  ceres::AutoDiffCostFunction<VelocityLimitFunctor<3>, 1, 6> car_twin(
      new VelocityLimitFunctor<3>{1.5, 1.0 / 0.05});
  const std::vector<std::vector<double>> velocities = {
      {1.2, 1.6}, {-0.3, 2.0}, {0.6, -0.7}, {0.0, 0.0}, {1.0 + 1e-3, 0.0}, {1.0 - 1e-3, 0.0}};
  for (const auto& v : velocities) {
    const double x2[4] = {1.0, 2.0, v[0], v[1]};
    EXPECT_TRUE(jacobiansMatchNumeric(point, {x2})) << v[0] << ", " << v[1];
    const double x3[6] = {1.0, 2.0, kPi - 1e-3, 1.5 * v[0], 1.5 * v[1], 0.3};
    EXPECT_TRUE(jacobiansMatchNumeric(car, {x3})) << v[0] << ", " << v[1];
    testing::expectSameEvaluation(car, car_twin, {x3}, kTwinTolerance);
  }
  EXPECT_THROW(VelocityLimitFactor<2>(0.0, 0.1), std::invalid_argument);
  EXPECT_THROW(VelocityLimitFactor<2>(1.0, -0.1), std::invalid_argument);
}

TEST(YawRateLimitFactor, HingeAboveTheLimitOnlyEitherWay) {
  const YawRateLimitFactor factor(3.0, 0.1);
  const double left[6] = {0.0, 0.0, 0.5, 0.3, 0.1, 3.5};
  const double right[6] = {0.0, 0.0, 0.5, 0.3, 0.1, -4.0};
  const double within[6] = {0.0, 0.0, 0.5, 5.0, 5.0, -2.9};  // speed is not limited here
  EXPECT_NEAR(evaluate(factor, {left}).residuals[0], (3.5 - 3.0) / 0.1, kTolerance);
  EXPECT_NEAR(evaluate(factor, {right}).residuals[0], (4.0 - 3.0) / 0.1, kTolerance);
  const testing::Evaluation e = evaluate(factor, {within});
  EXPECT_EQ(e.residuals[0], 0.0);
  for (double j : e.jacobians[0]) EXPECT_EQ(j, 0.0);
}

TEST(YawRateLimitFactor, JacobiansMatchNumericAndAutodiff) {
  const YawRateLimitFactor factor(2.0, 0.05);
  ceres::AutoDiffCostFunction<YawRateLimitFunctor, 1, 6> twin(
      new YawRateLimitFunctor{2.0, 1.0 / 0.05});
  for (double rate : {-3.0, -2.0 - 1e-3, -1.0, 0.0, 1.5, 2.0 + 1e-3, 6.0}) {
    const double x[6] = {1.0, 2.0, kPi - 1e-3, 0.4, -0.2, rate};
    EXPECT_TRUE(jacobiansMatchNumeric(factor, {x})) << rate;
    testing::expectSameEvaluation(factor, twin, {x}, kTwinTolerance);
  }
  EXPECT_THROW(YawRateLimitFactor(0.0, 0.1), std::invalid_argument);
  EXPECT_THROW(YawRateLimitFactor(3.0, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace riskplan
