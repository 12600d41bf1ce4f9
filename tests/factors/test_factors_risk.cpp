// RiskFactor and InterpolatedRiskFactor on a GP trained on samples of a known hazard.

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <stdexcept>
#include <vector>

#include "factor_test_utils.h"
#include "riskplan/core/hazard_field.h"
#include "riskplan/factors/gp_motion_model.h"
#include "riskplan/factors/interpolated_risk_factor.h"
#include "riskplan/factors/risk_batch.h"
#include "riskplan/factors/risk_factor.h"
#include "riskplan/gp/gaussian_process.h"
#include "riskplan/gp/risk_cost.h"
#include "riskplan/gp/risk_metric.h"

namespace riskplan {
namespace {

using testing::evaluate;
using testing::jacobiansMatchNumeric;

constexpr double kTolerance = 1e-9;
constexpr double kSigmaRisk = 0.5;
constexpr double kPi = 3.14159265358979323846;
constexpr std::uint64_t kSensorSeed = 20210101;

// One source with its peak at (5, 5); a 9 × 9 grid of noisy readings on [3, 7]², 0.5 m apart.
std::shared_ptr<GaussianProcess> trainedGp() {
  HazardSource source;
  source.centre = Eigen::Vector2d(5.0, 5.0);
  source.orbit_radius = 0.0;
  HazardSensor sensor(HazardField({source}), 0.5, kSensorSeed);
  auto gp = std::make_shared<GaussianProcess>(GpHyperparameters{400.0, 0.7, 0.5});
  for (int i = 0; i <= 8; ++i) {
    for (int j = 0; j <= 8; ++j) {
      const Eigen::Vector2d p(3.0 + 0.5 * i, 3.0 + 0.5 * j);
      gp->addSample(p, sensor.measure(p));
    }
  }
  return gp;
}

RiskCostParameters cvarParameters(RiskGradientForm form) {
  RiskCostParameters parameters;
  parameters.metric = RiskMetricKind::kConditionalValueAtRisk;
  parameters.beta = 0.05;
  parameters.alpha = 30.0;
  parameters.gamma = 0.1;
  parameters.gradient_form = form;
  return parameters;
}

class RiskFactorTest : public ::testing::Test {
 protected:
  RiskFactorTest()
      : gp_(trainedGp()),
        exact_(std::make_shared<RiskCost>(gp_, cvarParameters(RiskGradientForm::kExact))),
        conservative_(
            std::make_shared<RiskCost>(gp_, cvarParameters(RiskGradientForm::kConservative))) {}

  // Point on the ray from the peak at angle a where r_β = α (bisection; r falls along it).
  Eigen::Vector2d thresholdPoint(double angle) const {
    const Eigen::Vector2d peak(5.0, 5.0);
    const Eigen::Vector2d dir(std::cos(angle), std::sin(angle));
    double lo = 0.0, hi = 2.0;
    for (int it = 0; it < 200; ++it) {
      const double mid = 0.5 * (lo + hi);
      (exact_->risk(peak + mid * dir) > 30.0 ? lo : hi) = mid;
    }
    return peak + lo * dir;
  }

  std::shared_ptr<GaussianProcess> gp_;
  std::shared_ptr<const RiskCost> exact_;
  std::shared_ptr<const RiskCost> conservative_;
};

TEST_F(RiskFactorTest, ResidualIsCostMinusOneOverSigma) {
  const RiskFactor<2> factor(exact_, kSigmaRisk);
  const double hot[4] = {5.31, 4.83, 0.0, 0.0};
  const double cool[4] = {3.1, 7.2, 0.0, 0.0};
  const RiskCostValue v = exact_->evaluate(Eigen::Vector2d(hot[0], hot[1]));
  ASSERT_GT(v.cost, 1.0);  // the GP learned the peak: the constraint is violated there
  EXPECT_NEAR(evaluate(factor, {hot}).residuals[0], (v.cost - 1.0) / kSigmaRisk,
              kTolerance * v.cost);
  EXPECT_EQ(evaluate(factor, {cool}).residuals[0], 0.0);
}

// Exact gradient form only: the conservative "gradient" is not a derivative (below).
TEST_F(RiskFactorTest, ExactJacobiansMatchNumeric) {
  const RiskFactor<2> point(exact_, kSigmaRisk);
  const RiskFactor<3> car(exact_, kSigmaRisk);
  const std::vector<Eigen::Vector2d> positions = {
      {5.31, 4.83},  // violated, near the peak
      {5.9, 5.6},    // violated, on the flank
      {3.1, 7.2},    // constraint holds: f = 1, zero Jacobian
      {-1.3, -0.8},  // off the data (and the map): prior σ makes CVaR exceed α
      {8.4, 4.0},    // beyond the data's edge: same
  };
  for (const Eigen::Vector2d& p : positions) {
    const double x2[4] = {p.x(), p.y(), 0.3, -0.2};
    EXPECT_TRUE(jacobiansMatchNumeric(point, {x2})) << p.transpose();
    for (const double theta : {kPi - 1e-3, -kPi + 1e-3, 0.4}) {
      const double x3[6] = {p.x(), p.y(), theta, 0.3, -0.2, 0.1};
      EXPECT_TRUE(jacobiansMatchNumeric(car, {x3})) << p.transpose() << " theta " << theta;
    }
  }
  EXPECT_GT(evaluate(point, {std::vector<double>{-1.3, -0.8, 0.0, 0.0}.data()}).residuals[0], 0.0);
}

// At the kink φ = 0 the one-sided derivatives differ (γ∇r vs 0): check 5 mm either side.
TEST_F(RiskFactorTest, NearRiskThreshold) {
  const RiskFactor<2> factor(exact_, kSigmaRisk);
  for (const double angle : {0.3, 2.1, -2.0}) {
    const Eigen::Vector2d kink = thresholdPoint(angle);
    const Eigen::Vector2d dir(std::cos(angle), std::sin(angle));
    const double at[4] = {kink.x(), kink.y(), 0.0, 0.0};
    EXPECT_NEAR(evaluate(factor, {at}).residuals[0], 0.0, 1e-8);
    for (const double offset : {-5e-3, 5e-3}) {
      const Eigen::Vector2d p = kink + offset * dir;
      const double x[4] = {p.x(), p.y(), 0.0, 0.0};
      EXPECT_TRUE(jacobiansMatchNumeric(factor, {x})) << angle << " " << offset;
      const double r = evaluate(factor, {x}).residuals[0];
      if (offset < 0.0) {
        EXPECT_GT(r, 0.0);
      } else {
        EXPECT_EQ(r, 0.0);
      }
    }
  }
}

// The conservative form's Jacobian is its formula, component j:
//   γ f (∂μ/∂x_j + c_β sqrt(Cov[∂g/∂x]_jj)) / σ_risk.
TEST_F(RiskFactorTest, ConservativeJacobianIsItsFormula) {
  const RiskFactor<3> factor(conservative_, kSigmaRisk);
  const RiskMetric metric(RiskMetricKind::kConditionalValueAtRisk, 0.05);
  int compared = 0;
  for (const Eigen::Vector2d& p :
       {Eigen::Vector2d(5.31, 4.83), Eigen::Vector2d(5.9, 5.6), Eigen::Vector2d(-1.3, -0.8)}) {
    const GpPrediction prediction = gp_->predict(p);
    const Eigen::Matrix2d cov = gp_->gradientCovariance(p);
    const double risk = metric.value(prediction.mean, prediction.stddev);
    ASSERT_GT(risk, 30.0);
    const double f = std::exp(0.1 * (risk - 30.0));
    const double x[6] = {p.x(), p.y(), 0.5, 1.0, 0.0, 0.0};
    const testing::Evaluation e = evaluate(factor, {x});
    EXPECT_NEAR(e.residuals[0], (f - 1.0) / kSigmaRisk, 1e-9 * f);
    for (int j = 0; j < 2; ++j) {
      const double expected = 0.1 * f *
                              (prediction.d_mean[j] + metric.coefficient() * std::sqrt(cov(j, j))) /
                              kSigmaRisk;
      EXPECT_NEAR(e.jacobians[0][j], expected, 1e-9 * (1.0 + std::abs(expected)));
      ++compared;
    }
    for (int j = 2; j < 6; ++j) EXPECT_EQ(e.jacobians[0][j], 0.0);
  }
  EXPECT_EQ(compared, 6);
}

// The factor reads the GP through the shared handle: a sample added by the owner after the
// factor was built changes the next evaluation.
TEST_F(RiskFactorTest, SeesGpUpdatesMadeByTheOwner) {
  const RiskFactor<2> factor(exact_, kSigmaRisk);
  const double x[4] = {1.0, 8.5, 0.0, 0.0};  // far from the data: CVaR from the prior σ alone
  const double before = evaluate(factor, {x}).residuals[0];
  gp_->addSample(Eigen::Vector2d(1.0, 8.5), 0.0);
  const double after = evaluate(factor, {x}).residuals[0];
  EXPECT_GT(before, 0.0);
  EXPECT_LT(after, before);
  gp_->addSample(Eigen::Vector2d(1.0, 8.5), 150.0);  // a second, hot reading: mean ≈ 75
  EXPECT_GT(evaluate(factor, {x}).residuals[0], after);
}

TEST_F(RiskFactorTest, InterpolatedEqualsPlainAtConstantVelocity) {
  const double dt = 0.2041;
  const double v[3] = {1.2, 0.9, 0.4};
  const double a[6] = {4.7, 4.6, 0.5, v[0], v[1], v[2]};
  const double b[6] = {a[0] + v[0] * dt, a[1] + v[1] * dt, a[2] + v[2] * dt, v[0], v[1], v[2]};
  const RiskFactor<3> plain(exact_, kSigmaRisk);
  for (const double tau : {0.0, 0.05, 0.1333, dt}) {
    const InterpolatedRiskFactor<3> interpolated(exact_, kSigmaRisk, dt, tau);
    const double x_tau[6] = {
        a[0] + v[0] * tau, a[1] + v[1] * tau, a[2] + v[2] * tau, v[0], v[1], v[2]};
    const double r_plain = evaluate(plain, {x_tau}).residuals[0];
    EXPECT_GT(r_plain, 0.0);
    EXPECT_NEAR(evaluate(interpolated, {a, b}).residuals[0], r_plain, 1e-9 * r_plain);
  }
}

TEST_F(RiskFactorTest, InterpolatedExactJacobiansMatchNumeric) {
  const double dt = 0.2041;
  const std::vector<std::pair<std::vector<double>, std::vector<double>>> pairs = {
      {{4.7, 4.6, 1.2, 0.9}, {4.95, 4.8, 1.1, 1.0}},
      {{5.8, 5.5, -0.5, 0.2}, {5.7, 5.6, -0.4, 0.6}},
      {{-1.3, -0.8, 0.2, 0.1}, {-1.25, -0.78, 0.3, 0.1}},
  };
  for (const double tau : {0.034, 0.102, 0.17}) {
    const InterpolatedRiskFactor<2> factor(exact_, kSigmaRisk, dt, tau);
    for (const auto& [a, b] : pairs) {
      EXPECT_TRUE(jacobiansMatchNumeric(factor, {a.data(), b.data()})) << "tau " << tau;
    }
  }
  const double a3[6] = {4.7, 4.6, kPi - 1e-3, 1.2, 0.9, 0.3};
  const double b3[6] = {4.95, 4.8, kPi + 0.05, 1.1, 1.0, 0.2};
  const InterpolatedRiskFactor<3> car(exact_, kSigmaRisk, dt, 0.07);
  EXPECT_TRUE(jacobiansMatchNumeric(car, {a3, b3}));
}

TEST_F(RiskFactorTest, InterpolatedConservativeJacobianIsChainedFormula) {
  const double dt = 0.2;
  const double tau = 0.07;
  const InterpolatedRiskFactor<2> interpolated(conservative_, kSigmaRisk, dt, tau);
  const RiskFactor<2> plain(conservative_, kSigmaRisk);
  const double a[4] = {4.7, 4.6, 1.2, 0.9};
  const double b[4] = {4.95, 4.8, 1.1, 1.0};
  const GpInterpolationCoefficients c = gpInterpolationCoefficients(tau, dt);
  double q[2];
  gpInterpolateConfiguration(c, 2, a, b, q);
  const double x_tau[4] = {q[0], q[1], 0.0, 0.0};
  const testing::Evaluation e_plain = evaluate(plain, {x_tau});
  const testing::Evaluation e = evaluate(interpolated, {a, b});
  for (int j = 0; j < 2; ++j) {
    const double g = e_plain.jacobians[0][j];
    EXPECT_NE(g, 0.0);
    EXPECT_NEAR(e.jacobians[0][j], c.lambda_qq * g, 1e-12 * std::abs(g));
    EXPECT_NEAR(e.jacobians[0][2 + j], c.lambda_qv * g, 1e-12 * std::abs(g));
    EXPECT_NEAR(e.jacobians[1][j], c.psi_qq * g, 1e-12 * std::abs(g));
    EXPECT_NEAR(e.jacobians[1][2 + j], c.psi_qv * g, 1e-12 * std::abs(g));
  }
}

// A batch prepared at the factors' points gives each factor the value it computes alone (up to
// rounding), Jacobians included, in both gradient forms; once a block moves, the stale slot is
// not used and the factor is exact again; the numeric check runs through the batch path.
TEST_F(RiskFactorTest, BatchedFactorsEqualTheirOwnEvaluation) {
  const double dt = 0.2041;
  double a[6] = {4.7, 4.6, 0.5, 1.2, 0.9, 0.3};   // near the peak: the skip rule cannot settle
  double b[6] = {4.95, 4.8, 0.55, 1.1, 1.0, 0.2};
  double far[6] = {3.1, 7.2, 0.0, 0.3, 0.0, 0.0};  // f = 1 there
  for (const auto& cost : {exact_, conservative_}) {
    RiskBatch batch(cost, 3);
    const RiskFactor<3> alone_a(cost, kSigmaRisk), alone_far(cost, kSigmaRisk);
    const InterpolatedRiskFactor<3> alone_mid(cost, kSigmaRisk, dt, 0.07);
    const int slot_a = batch.addSupportPoint(a);
    const RiskFactor<3> batched_a(cost, kSigmaRisk, &batch, slot_a);
    const RiskFactor<3> batched_far(cost, kSigmaRisk, &batch, batch.addSupportPoint(far));
    const InterpolatedRiskFactor<3> batched_mid(
        cost, kSigmaRisk, dt, 0.07, &batch,
        batch.addInterpolatedPoint(a, b, gpInterpolationCoefficients(0.07, dt)));
    batch.PrepareForEvaluation(true, true);
    ASSERT_EQ(batch.numBatches(), 1);
    ASSERT_NE(batch.lookup(slot_a, Eigen::Vector2d(a[0], a[1]), true), nullptr);  // in use
    const auto expectSame = [](const testing::Evaluation& batched,
                               const testing::Evaluation& alone) {
      ASSERT_EQ(batched.residuals.size(), alone.residuals.size());
      EXPECT_NEAR(batched.residuals[0], alone.residuals[0],
                  1e-10 * (1.0 + std::abs(alone.residuals[0])));
      for (std::size_t block = 0; block < alone.jacobians.size(); ++block) {
        for (std::size_t j = 0; j < alone.jacobians[block].size(); ++j) {
          EXPECT_NEAR(batched.jacobians[block][j], alone.jacobians[block][j],
                      1e-10 * (1.0 + std::abs(alone.jacobians[block][j])));
        }
      }
    };
    const testing::Evaluation e_a = evaluate(batched_a, {a});
    EXPECT_GT(e_a.residuals[0], 0.0);
    expectSame(e_a, evaluate(alone_a, {a}));
    expectSame(evaluate(batched_mid, {a, b}), evaluate(alone_mid, {a, b}));
    expectSame(evaluate(batched_far, {far}), evaluate(alone_far, {far}));
    EXPECT_EQ(evaluate(batched_far, {far}).residuals[0], 0.0);
    // Moved since the batch was prepared: the factor evaluates the new point itself.
    a[0] += 0.13;
    expectSame(evaluate(batched_a, {a}), evaluate(alone_a, {a}));
    expectSame(evaluate(batched_mid, {a, b}), evaluate(alone_mid, {a, b}));
    a[0] -= 0.13;
  }
  RiskBatch batch(exact_, 3);
  const RiskFactor<3> batched(exact_, kSigmaRisk, &batch, batch.addSupportPoint(a));
  batch.PrepareForEvaluation(true, true);
  EXPECT_TRUE(jacobiansMatchNumeric(batched, {a}));
}

// Ceres' calls: a residual-only preparation is not used for a Jacobian, and a second call at
// the same point with nothing new to compute runs no batch.
TEST_F(RiskFactorTest, BatchPreparesGradientsOnlyWhenAsked) {
  const double x[4] = {5.31, 4.83, 0.0, 0.0};
  RiskBatch batch(exact_, 2);
  const int slot = batch.addSupportPoint(x);
  const Eigen::Vector2d p(x[0], x[1]);
  EXPECT_EQ(batch.lookup(slot, p, false), nullptr);  // not prepared yet
  batch.PrepareForEvaluation(false, true);
  ASSERT_NE(batch.lookup(slot, p, false), nullptr);
  EXPECT_EQ(batch.lookup(slot, p, true), nullptr);
  batch.PrepareForEvaluation(false, false);
  EXPECT_EQ(batch.numBatches(), 1);
  batch.PrepareForEvaluation(true, false);
  EXPECT_EQ(batch.numBatches(), 2);
  ASSERT_NE(batch.lookup(slot, p, true), nullptr);
  EXPECT_GT(batch.lookup(slot, p, true)->gradient.norm(), 0.0);
  EXPECT_EQ(batch.lookup(slot + 1, p, false), nullptr);
  EXPECT_THROW(RiskBatch(nullptr, 2), std::invalid_argument);
  EXPECT_THROW(RiskBatch(exact_, 1), std::invalid_argument);
}

TEST_F(RiskFactorTest, RejectsBadArguments) {
  EXPECT_THROW(RiskFactor<2>(nullptr, kSigmaRisk), std::invalid_argument);
  EXPECT_THROW(RiskFactor<2>(exact_, 0.0), std::invalid_argument);
  EXPECT_THROW(InterpolatedRiskFactor<2>(exact_, kSigmaRisk, 0.2, 0.25), std::invalid_argument);
  EXPECT_THROW(InterpolatedRiskFactor<3>(exact_, -1.0, 0.2, 0.1), std::invalid_argument);
}

}  // namespace
}  // namespace riskplan
