// GP motion model (Φ, Q, Q⁻¹, whitening, Λ, Ψ), GpPriorFactor and StatePriorFactor.

#include <ceres/autodiff_cost_function.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <stdexcept>

#include "factor_test_utils.h"
#include "riskplan/factors/gp_motion_model.h"
#include "riskplan/factors/gp_prior_factor.h"
#include "riskplan/factors/state_prior_factor.h"

namespace riskplan {
namespace {

using testing::jacobiansMatchNumeric;

constexpr double kTolerance = 1e-10;

ConfigMatrix<2> nonTrivialQc2() {
  ConfigMatrix<2> qc;
  qc << 2.0, 0.3, 0.3, 0.7;
  return qc;
}

ConfigMatrix<3> nonTrivialQc3() {
  ConfigMatrix<3> qc;
  qc << 1.5, 0.2, -0.1, 0.2, 0.8, 0.05, -0.1, 0.05, 0.4;
  return qc;
}

TEST(GpMotionModel, InformationIsInverseOfCovariance) {
  for (const double tau : {0.05, 0.2, 1.0, 3.0}) {
    const StateMatrix<3> q = gpProcessCovariance<3>(tau, nonTrivialQc3());
    const StateMatrix<3> info = gpProcessInformation<3>(tau, nonTrivialQc3());
    const double scale = info.cwiseAbs().maxCoeff() * q.cwiseAbs().maxCoeff();
    EXPECT_LT((q * info - StateMatrix<3>::Identity()).cwiseAbs().maxCoeff(), kTolerance * scale)
        << "tau = " << tau;
  }
}

TEST(GpMotionModel, WhiteningIsUpperAndSquaresToInformation) {
  for (const double tau : {0.05, 0.2041, 1.0}) {
    const StateMatrix<2> u = gpWhitening<2>(tau, nonTrivialQc2());
    const StateMatrix<2> info = gpProcessInformation<2>(tau, nonTrivialQc2());
    EXPECT_LT((u.transpose() * u - info).cwiseAbs().maxCoeff(),
              kTolerance * info.cwiseAbs().maxCoeff());
    EXPECT_LT(u.triangularView<Eigen::StrictlyLower>().toDenseMatrix().cwiseAbs().maxCoeff(),
              kTolerance);
  }
  // Whitened residual reproduces the Mahalanobis cost: ‖U e‖² = eᵀQ⁻¹e.
  const StateMatrix<3> u = gpWhitening<3>(0.3, nonTrivialQc3());
  const StateMatrix<3> info = gpProcessInformation<3>(0.3, nonTrivialQc3());
  StateVector<3> e;
  e << 0.1, -0.4, 0.25, 1.0, 0.3, -0.7;
  EXPECT_NEAR((u * e).squaredNorm(), e.dot(info * e), kTolerance * e.dot(info * e));
}

TEST(GpMotionModel, RejectsBadInput) {
  EXPECT_THROW(gpProcessCovariance<2>(0.0, ConfigMatrix<2>::Identity()), std::invalid_argument);
  EXPECT_THROW(gpProcessInformation<2>(-1.0, ConfigMatrix<2>::Identity()), std::invalid_argument);
  ConfigMatrix<2> indefinite;
  indefinite << 1.0, 2.0, 2.0, 1.0;
  EXPECT_THROW(gpWhitening<2>(1.0, indefinite), std::invalid_argument);
  ConfigMatrix<2> asymmetric;
  asymmetric << 1.0, 0.5, 0.0, 1.0;
  EXPECT_THROW(gpWhitening<2>(1.0, asymmetric), std::invalid_argument);
  EXPECT_THROW(gpInterpolationCoefficients(0.3, 0.2), std::invalid_argument);
  EXPECT_THROW(gpInterpolationCoefficients(-0.01, 0.2), std::invalid_argument);
  EXPECT_THROW(gpInterpolationCoefficients(0.1, 0.0), std::invalid_argument);
}

// The closed form of docs/math.md#gp-interpolation equals the defining formula
// Λ = Φ(τ) − Q(τ)Φ(Δ−τ)ᵀQ(Δ)⁻¹Φ(Δ), Ψ = Q(τ)Φ(Δ−τ)ᵀQ(Δ)⁻¹, for a non-identity Qc.
TEST(GpMotionModel, ClosedFormInterpolationMatchesDefinition) {
  const double dt = 0.2041;
  for (const double tau : {0.01, 0.05, 0.1, 0.17}) {
    const ConfigMatrix<3> qc = nonTrivialQc3();
    const StateMatrix<3> psi = gpProcessCovariance<3>(tau, qc) *
                               gpTransition<3>(dt - tau).transpose() *
                               gpProcessInformation<3>(dt, qc);
    const StateMatrix<3> lambda = gpTransition<3>(tau) - psi * gpTransition<3>(dt);
    const GpInterpolationCoefficients c = gpInterpolationCoefficients(tau, dt);
    EXPECT_LT((gpInterpolationLambda<3>(c) - lambda).cwiseAbs().maxCoeff(), 1e-9) << tau;
    EXPECT_LT((gpInterpolationPsi<3>(c) - psi).cwiseAbs().maxCoeff(), 1e-9) << tau;
  }
}

TEST(GpMotionModel, InterpolationHitsEndpointsAndReproducesConstantVelocity) {
  const double dt = 0.25;
  const double x_i[4] = {1.0, 2.0, 0.7, -0.4};
  const double x_next[4] = {1.3, 1.8, -0.2, 0.9};
  double x[4];
  gpInterpolateState(gpInterpolationCoefficients(0.0, dt), 2, x_i, x_next, x);
  for (int j = 0; j < 4; ++j) EXPECT_NEAR(x[j], x_i[j], kTolerance);
  gpInterpolateState(gpInterpolationCoefficients(dt, dt), 2, x_i, x_next, x);
  for (int j = 0; j < 4; ++j) EXPECT_NEAR(x[j], x_next[j], kTolerance);

  // Constant velocity v: x(τ) = [q0 + vτ; v] exactly.
  const double v[3] = {0.8, -0.3, 0.25};
  const double a[6] = {1.0, 2.0, 3.1, v[0], v[1], v[2]};
  const double b[6] = {1.0 + v[0] * dt, 2.0 + v[1] * dt, 3.1 + v[2] * dt, v[0], v[1], v[2]};
  for (const double tau : {0.03, 0.1, 0.125, 0.2}) {
    double xt[6];
    gpInterpolateState(gpInterpolationCoefficients(tau, dt), 3, a, b, xt);
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(xt[j], a[j] + v[j] * tau, kTolerance);
      EXPECT_NEAR(xt[3 + j], v[j], kTolerance);
    }
    double q[3];
    gpInterpolateConfiguration(gpInterpolationCoefficients(tau, dt), 3, a, b, q);
    for (int j = 0; j < 3; ++j) EXPECT_EQ(q[j], xt[j]);
  }
}

// Hand values at the midpoint s = ½ of the cubic Hermite from q = 0 (slope 1) to q = 1
// (slope 0) over Δ = 1.
TEST(GpMotionModel, HermiteMidpointValue) {
  const double a[4] = {0.0, 0.0, 1.0, 0.0};
  const double b[4] = {1.0, 0.0, 0.0, 0.0};
  double x[4];
  gpInterpolateState(gpInterpolationCoefficients(0.5, 1.0), 2, a, b, x);
  // q = (1 − 3s² + 2s³)·0 + (s − 2s² + s³)·1 + (3s² − 2s³)·1 = 1/8 + 1/2.
  EXPECT_NEAR(x[0], 0.125 + 0.5, kTolerance);
  // q̇ = (1 − 4s + 3s²)·1 + 6s(1 − s)·1 = −1/4 + 3/2.
  EXPECT_NEAR(x[2], -0.25 + 1.5, kTolerance);
}

template <int D>
struct GpPriorFunctor {
  StateMatrix<D> whitening;
  double dt;
  template <typename T>
  bool operator()(const T* x_i, const T* x_next, T* r) const {
    GpPriorFactor<D>::residual(whitening, dt, x_i, x_next, r);
    return true;
  }
};

TEST(GpPriorFactor, ZeroAtConstantVelocity) {
  const double dt = 0.2041;
  const GpPriorFactor<3> factor(dt, nonTrivialQc3());
  const double v[3] = {0.8, -0.3, 1.25};
  const double a[6] = {1.0, 2.0, 3.0, v[0], v[1], v[2]};
  const double b[6] = {1.0 + v[0] * dt, 2.0 + v[1] * dt, 3.0 + v[2] * dt, v[0], v[1], v[2]};
  const double* blocks[2] = {a, b};
  double r[6];
  ASSERT_TRUE(factor.Evaluate(blocks, r, nullptr));
  for (double ri : r) EXPECT_NEAR(ri, 0.0, kTolerance);
}

TEST(GpPriorFactor, CostIsMahalanobisOfPredictionError) {
  const double dt = 0.5;
  const GpPriorFactor<2> factor(dt, nonTrivialQc2());
  const double a[4] = {1.0, 2.0, 0.5, -0.2};
  const double b[4] = {1.4, 1.7, 0.1, 0.3};
  const double* blocks[2] = {a, b};
  Eigen::Vector4d r;
  ASSERT_TRUE(factor.Evaluate(blocks, r.data(), nullptr));
  const Eigen::Vector4d e = gpTransition<2>(dt) * Eigen::Map<const Eigen::Vector4d>(a) -
                            Eigen::Map<const Eigen::Vector4d>(b);
  const double mahalanobis = e.dot(gpProcessInformation<2>(dt, nonTrivialQc2()) * e);
  EXPECT_NEAR(r.squaredNorm(), mahalanobis, 1e-10 * mahalanobis);
}

TEST(GpPriorFactor, JacobiansMatchNumericAndAutodiff) {
  const double dt = 0.2041;
  const GpPriorFactor<2> point(dt, nonTrivialQc2());
  const GpPriorFactor<3> car(dt, nonTrivialQc3());
  ceres::AutoDiffCostFunction<GpPriorFunctor<3>, 6, 6, 6> car_twin(
      new GpPriorFunctor<3>{car.whitening(), dt});
  const double a2[4] = {1.0, 2.0, 0.5, -0.2};
  const double b2[4] = {1.4, 1.7, 0.1, 0.3};
  EXPECT_TRUE(jacobiansMatchNumeric(point, {a2, b2}));
  // θ near ±π and unwrapped beyond: the prior is linear, θ is just a coordinate.
  for (const double theta : {3.14059, -3.14059, 9.4, 0.0}) {
    const double a3[6] = {1.0, 2.0, theta, 0.5, -0.2, 0.7};
    const double b3[6] = {1.4, 1.7, theta + 0.1, 0.1, 0.3, 0.2};
    EXPECT_TRUE(jacobiansMatchNumeric(car, {a3, b3})) << "theta = " << theta;
    testing::expectSameEvaluation(car, car_twin, {a3, b3}, 1e-9);
  }
}

TEST(GpPriorFactor, HandlesMissingJacobianBlocks) {
  const GpPriorFactor<2> factor(0.2);
  const double a[4] = {1.0, 2.0, 0.5, -0.2};
  const double b[4] = {1.4, 1.7, 0.1, 0.3};
  const double* blocks[2] = {a, b};
  double r[4];
  double j1[16];
  double* jacobians[2] = {nullptr, j1};
  ASSERT_TRUE(factor.Evaluate(blocks, r, jacobians));
  // ∂r/∂x_{i+1} = −U.
  const StateMatrix<2> u = gpWhitening<2>(0.2, ConfigMatrix<2>::Identity());
  for (int row = 0; row < 4; ++row) {
    for (int col = 0; col < 4; ++col) EXPECT_NEAR(j1[row * 4 + col], -u(row, col), kTolerance);
  }
}

TEST(GpPriorFactor, RejectsBadInterval) {
  EXPECT_THROW(GpPriorFactor<2>(0.0), std::invalid_argument);
  EXPECT_THROW(GpPriorFactor<3>(-0.1), std::invalid_argument);
}

TEST(StatePriorFactor, ResidualAndJacobians) {
  StateVector<3> mean;
  mean << 1.0, 2.0, 3.1, 0.0, 0.0, 0.0;
  const StatePriorFactor<3> factor(mean, 1e-2);
  const double x[6] = {1.01, 1.98, 3.1, 0.02, 0.0, -0.01};
  const double* blocks[1] = {x};
  double r[6];
  ASSERT_TRUE(factor.Evaluate(blocks, r, nullptr));
  EXPECT_NEAR(r[0], 1.0, 1e-9);
  EXPECT_NEAR(r[1], -2.0, 1e-9);
  EXPECT_NEAR(r[5], -1.0, 1e-9);
  EXPECT_TRUE(jacobiansMatchNumeric(factor, {x}));
  EXPECT_THROW(StatePriorFactor<2>(StateVector<2>::Zero(), 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace riskplan
