#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <vector>

#include "riskplan/core/hazard_field.h"
#include "riskplan/gp/risk_cost.h"

namespace riskplan {
namespace {

constexpr double kStep = 1e-6;               // central-difference step, m
constexpr double kGradientTolerance = 1e-5;  // relative to max(1, |∇f|)
constexpr double kFormulaTolerance = 1e-12;  // relative, same formula computed twice

// A GP fitted (fixed hyperparameters) to 80 noisy readings of one hazard source on [−3, 3]².
std::shared_ptr<GaussianProcess> makeGp() {
  HazardSource source;
  source.centre = Eigen::Vector2d(0.0, -1.5);  // τ = 0: peak at (0, 0)
  HazardSensor sensor(HazardField({source}), 0.5, 3);
  auto gp = std::make_shared<GaussianProcess>(GpHyperparameters{400.0, 1.0, 0.5});
  for (int i = 0; i < 9; ++i) {
    for (int j = 0; j < 9; ++j) {
      if (i == 8 && j == 8) continue;
      const Eigen::Vector2d p(-3.0 + 0.75 * i, -3.0 + 0.75 * j);
      gp->addSample(p, sensor.measure(p));
    }
  }
  return gp;
}

RiskCostParameters makeParameters(RiskMetricKind kind, RiskGradientForm form) {
  RiskCostParameters parameters;
  parameters.metric = kind;
  parameters.beta = 0.05;
  parameters.alpha = 30.0;
  parameters.gamma = 0.1;
  parameters.gradient_form = form;
  return parameters;
}

Eigen::Vector2d centralDifference(const RiskCost& cost, const Eigen::Vector2d& x) {
  Eigen::Vector2d gradient;
  for (int j = 0; j < 2; ++j) {
    Eigen::Vector2d step = Eigen::Vector2d::Zero();
    step(j) = kStep;
    gradient(j) =
        (cost.evaluate(x + step, false).cost - cost.evaluate(x - step, false).cost) / (2.0 * kStep);
  }
  return gradient;
}

const std::vector<RiskMetricKind> kKinds = {RiskMetricKind::kExpectation,
                                            RiskMetricKind::kValueAtRisk,
                                            RiskMetricKind::kConditionalValueAtRisk};

TEST(RiskCost, ValueFollowsTheDefinition) {
  const auto gp = makeGp();
  for (const RiskMetricKind kind : kKinds) {
    const RiskCost cost(gp, makeParameters(kind, RiskGradientForm::kExact));
    for (const Eigen::Vector2d& x : {Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(0.5, -0.4),
                                     Eigen::Vector2d(2.5, 2.5), Eigen::Vector2d(10.0, 0.0)}) {
      // predict(x, false) and predict(x, true) take different solve paths: equal to round-off.
      const GpPrediction prediction = gp->predict(x, false);
      const double risk = cost.metric().value(prediction.mean, prediction.stddev);
      const double phi = 30.0 - risk;
      const RiskCostValue value = cost.evaluate(x);
      EXPECT_NEAR(value.risk, risk, kFormulaTolerance * std::max(1.0, std::abs(risk)));
      EXPECT_DOUBLE_EQ(cost.risk(x), risk);
      EXPECT_NEAR(value.phi, phi, kFormulaTolerance * std::max(1.0, std::abs(risk)));
      const double f = std::max(std::exp(-0.1 * phi), 1.0);
      EXPECT_NEAR(value.cost, f, kFormulaTolerance * f);
      EXPECT_GE(value.cost, 1.0);
    }
  }
}

TEST(RiskCost, ExactGradientMatchesCentralDifferences) {
  const auto gp = makeGp();
  // A grid over and beyond the data: violated near the peak (on and between samples),
  // satisfied further out and far from the data. Points within 0.5 hazard units of the kink
  // φ = 0 are skipped (a central difference straddling it is meaningless).
  std::vector<Eigen::Vector2d> points;
  for (int i = 0; i < 9; ++i) {
    for (int j = 0; j < 9; ++j) points.emplace_back(-2.9 + 0.71 * i, -3.1 + 0.73 * j);
  }
  points.emplace_back(12.0, 3.0);
  for (const RiskMetricKind kind : kKinds) {
    const RiskCost cost(gp, makeParameters(kind, RiskGradientForm::kExact));
    int violated = 0;
    int satisfied = 0;
    for (const Eigen::Vector2d& x : points) {
      const RiskCostValue value = cost.evaluate(x);
      if (std::abs(value.phi) < 0.5) continue;
      const Eigen::Vector2d numeric = centralDifference(cost, x);
      const double scale = std::max(1.0, numeric.norm());
      EXPECT_NEAR(value.gradient.x(), numeric.x(), kGradientTolerance * scale)
          << toString(kind) << " " << x.transpose();
      EXPECT_NEAR(value.gradient.y(), numeric.y(), kGradientTolerance * scale)
          << toString(kind) << " " << x.transpose();
      if (value.phi < 0.0) {
        ++violated;
        EXPECT_GT(value.cost, 1.0);
        EXPECT_GT(value.gradient.norm(), 0.0);
      } else {
        ++satisfied;
        EXPECT_EQ(value.cost, 1.0);
        EXPECT_EQ(value.gradient, Eigen::Vector2d::Zero());
      }
    }
    EXPECT_GE(violated, 5) << toString(kind);
    EXPECT_GE(satisfied, 20) << toString(kind);
  }
}

TEST(RiskCost, ConservativeGradientMatchesItsFormula) {
  const auto gp = makeGp();
  for (const RiskMetricKind kind : kKinds) {
    const RiskCost cost(gp, makeParameters(kind, RiskGradientForm::kConservative));
    const RiskCost exact(gp, makeParameters(kind, RiskGradientForm::kExact));
    for (const Eigen::Vector2d& x : {Eigen::Vector2d(0.1, 0.2), Eigen::Vector2d(-0.4, 0.3),
                                     Eigen::Vector2d(0.8, 0.6), Eigen::Vector2d(4.0, -4.0)}) {
      const GpPrediction prediction = gp->predict(x);
      const Eigen::Matrix2d covariance = gp->gradientCovariance(x);
      const double c = cost.metric().coefficient();
      const double r = prediction.mean + c * prediction.stddev;
      const double f = std::max(std::exp(0.1 * (r - 30.0)), 1.0);
      Eigen::Vector2d expected = Eigen::Vector2d::Zero();
      if (r > 30.0) {
        for (int j = 0; j < 2; ++j) {
          expected(j) = 0.1 * f * (prediction.d_mean(j) + c * std::sqrt(covariance(j, j)));
        }
      }
      const RiskCostValue value = cost.evaluate(x);
      EXPECT_NEAR((value.gradient - expected).norm(), 0.0,
                  kFormulaTolerance * std::max(1.0, expected.norm()))
          << toString(kind) << " " << x.transpose();
      EXPECT_DOUBLE_EQ(value.cost, f);
      EXPECT_DOUBLE_EQ(value.cost, exact.evaluate(x).cost);  // only the gradient differs
    }
  }
  // For the expectation c_β = 0, so both forms coincide.
  const RiskCost conservative(
      gp, makeParameters(RiskMetricKind::kExpectation, RiskGradientForm::kConservative));
  const RiskCost exact(gp, makeParameters(RiskMetricKind::kExpectation, RiskGradientForm::kExact));
  const Eigen::Vector2d x(0.1, 0.2);
  EXPECT_NEAR((conservative.evaluate(x).gradient - exact.evaluate(x).gradient).norm(), 0.0, 1e-9);
  // For CVaR they differ (the conservative form is not the gradient of f).
  const RiskCost cvar_conservative(
      gp, makeParameters(RiskMetricKind::kConditionalValueAtRisk, RiskGradientForm::kConservative));
  const RiskCost cvar_exact(
      gp, makeParameters(RiskMetricKind::kConditionalValueAtRisk, RiskGradientForm::kExact));
  EXPECT_GT((cvar_conservative.evaluate(x).gradient - cvar_exact.evaluate(x).gradient).norm(),
            1e-3);
}

TEST(RiskCost, FarBeyondAlphaTheCostGrowsLinearlyAndStaysFinite) {
  constexpr double kLinearFrom = 10.0;  // the exponent where the tangent takes over
  const auto gp = makeGp();
  RiskCostParameters parameters =
      makeParameters(RiskMetricKind::kConditionalValueAtRisk, RiskGradientForm::kExact);
  parameters.alpha = -1e4;  // γ(r − α) ≈ 1000 ≫ 10
  const RiskCost cost(gp, parameters);
  const Eigen::Vector2d x(0.3, -0.2);
  const RiskCostValue value = cost.evaluate(x);
  const double u = parameters.gamma * (value.risk - parameters.alpha);
  ASSERT_GT(u, kLinearFrom);
  EXPECT_TRUE(std::isfinite(value.cost));
  EXPECT_NEAR(value.cost, std::exp(kLinearFrom) * (1.0 + u - kLinearFrom), 1e-9 * value.cost);
  // The gradient does not vanish there, and it is still the derivative of the value.
  EXPECT_GT(value.gradient.norm(), 0.0);
  constexpr double kStep = 1e-6;
  for (int j = 0; j < 2; ++j) {
    Eigen::Vector2d e = Eigen::Vector2d::Zero();
    e(j) = kStep;
    const double numeric = (cost.evaluate(x + e).cost - cost.evaluate(x - e).cost) / (2 * kStep);
    EXPECT_NEAR(value.gradient(j), numeric, 1e-5 * std::abs(numeric) + 1e-6);
  }
}

TEST(RiskCost, ValueAndSlopeAreContinuousWhereTheTangentTakesOver) {
  const auto gp = makeGp();
  RiskCostParameters parameters =
      makeParameters(RiskMetricKind::kConditionalValueAtRisk, RiskGradientForm::kExact);
  const Eigen::Vector2d x(0.3, -0.2);
  const double risk = RiskCost(gp, parameters).risk(x);
  // Place α so that u = γ(r − α) is just below and just above the switch.
  auto at = [&](double u) {
    RiskCostParameters p = parameters;
    p.alpha = risk - u / p.gamma;
    return RiskCost(gp, p).evaluate(x);
  };
  const RiskCostValue below = at(10.0 - 1e-9), above = at(10.0 + 1e-9);
  EXPECT_NEAR(below.cost, above.cost, 1e-7 * below.cost);  // u differs by 2e-9
  EXPECT_NEAR((below.gradient - above.gradient).norm(), 0.0, 1e-6 * below.gradient.norm());
}

TEST(RiskCost, SeesTheGpsCurrentSamples) {
  auto gp = std::make_shared<GaussianProcess>(GpHyperparameters{400.0, 1.0, 0.5});
  const RiskCost cost(gp, makeParameters(RiskMetricKind::kExpectation, RiskGradientForm::kExact));
  EXPECT_EQ(cost.evaluate({0.0, 0.0}).cost, 1.0);  // prior mean 0 < α
  gp->addSample({0.0, 0.0}, 90.0);
  EXPECT_GT(cost.evaluate({0.0, 0.0}).cost, 1.0);
  EXPECT_EQ(cost.gpHandle(), gp);
  EXPECT_EQ(&cost.gp(), gp.get());
}

TEST(RiskCost, RejectsInvalidParameters) {
  const auto gp = makeGp();
  const RiskCostParameters good =
      makeParameters(RiskMetricKind::kConditionalValueAtRisk, RiskGradientForm::kExact);
  EXPECT_THROW(RiskCost(nullptr, good), std::invalid_argument);
  for (const double beta : {0.0, 1.0, -0.1, std::numeric_limits<double>::quiet_NaN()}) {
    RiskCostParameters p = good;
    p.beta = beta;
    EXPECT_THROW(RiskCost(gp, p), std::invalid_argument) << beta;
  }
  for (const double gamma : {0.0, -0.1, std::numeric_limits<double>::infinity(),
                             std::numeric_limits<double>::quiet_NaN()}) {
    RiskCostParameters p = good;
    p.gamma = gamma;
    EXPECT_THROW(RiskCost(gp, p), std::invalid_argument) << gamma;
  }
  for (const double alpha :
       {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    RiskCostParameters p = good;
    p.alpha = alpha;
    EXPECT_THROW(RiskCost(gp, p), std::invalid_argument) << alpha;
  }
  EXPECT_NO_THROW(RiskCost(gp, good));
}

// The skip rule (docs/math.md#risk-skip): f and ∇f bit-identical to evaluate() at every point,
// for every metric and gradient form, on a GP whose prior risk is under α (as the shipped
// scenarios'), with points on both sides of the rule so both branches are exercised.
TEST(RiskCost, EvaluateCostIsBitIdenticalToEvaluateAndSkipsWhereTheBoundAllows) {
  HazardSource source;
  source.centre = Eigen::Vector2d(0.0, -1.5);
  HazardSensor sensor(HazardField({source}), 0.5, 3);
  auto gp = std::make_shared<GaussianProcess>(GpHyperparameters{196.0, 1.0, 0.5});
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) {
      const Eigen::Vector2d p(-2.0 + 0.8 * i, -2.0 + 0.8 * j);
      gp->addSample(p, sensor.measure(p));
    }
  }
  for (RiskMetricKind kind : {RiskMetricKind::kExpectation, RiskMetricKind::kValueAtRisk,
                              RiskMetricKind::kConditionalValueAtRisk}) {
    for (RiskGradientForm form : {RiskGradientForm::kExact, RiskGradientForm::kConservative}) {
      const RiskCost cost(gp, makeParameters(kind, form));
      int skipped = 0, evaluated = 0;
      for (double x = -5.0; x <= 5.0; x += 0.25) {
        for (double y = -5.0; y <= 5.0; y += 0.25) {
          const Eigen::Vector2d p(x, y);
          const RiskCostValue full = cost.evaluate(p, true);
          const RiskCostValue fast = cost.evaluateCost(p, true);
          ASSERT_EQ(fast.cost, full.cost) << p.transpose();
          ASSERT_EQ(fast.gradient.x(), full.gradient.x()) << p.transpose();
          ASSERT_EQ(fast.gradient.y(), full.gradient.y()) << p.transpose();
          const double bound = gp->predictMean(p) +
                               std::max(cost.metric().coefficient(), 0.0) * 14.0;
          ASSERT_EQ(gp->predictMean(p), gp->predict(p, false).mean);
          (bound <= cost.parameters().alpha ? skipped : evaluated) += 1;
          ASSERT_GE(fast.risk, full.risk - 1e-12);  // the bound, or the risk itself
        }
      }
      EXPECT_GT(skipped, 0) << toString(kind);
      EXPECT_GT(evaluated, 0) << toString(kind);
    }
  }
}


// The batched evaluation over a grid that spans the hot source, its flanks and unexplored
// space: the skip rule settles the same points with the same bits, and the batched posterior
// gives every other point evaluateCost's value and gradient up to rounding, in every metric
// and gradient form (math.md#risk-batch).
TEST(RiskCost, EvaluateCostManyEqualsEvaluateCostAtEveryPoint) {
  const std::shared_ptr<GaussianProcess> gp = makeGp();
  std::vector<Eigen::Vector2d> points;
  for (double x = -5.0; x <= 5.0; x += 0.35) {
    for (double y = -5.0; y <= 5.0; y += 0.35) points.emplace_back(x, y);
  }
  for (RiskMetricKind kind : kKinds) {
    for (RiskGradientForm form : {RiskGradientForm::kExact, RiskGradientForm::kConservative}) {
      const RiskCost cost(gp, makeParameters(kind, form));
      for (const bool with_gradient : {false, true}) {
        const std::vector<RiskCostValue> batched = cost.evaluateCostMany(points, with_gradient);
        ASSERT_EQ(batched.size(), points.size());
        int above = 0;
        for (std::size_t k = 0; k < points.size(); ++k) {
          const RiskCostValue one = cost.evaluateCost(points[k], with_gradient);
          const double scale = 1.0 + std::abs(one.cost);
          ASSERT_NEAR(batched[k].cost, one.cost, 1e-11 * scale) << points[k].transpose();
          ASSERT_NEAR(batched[k].risk, one.risk, 1e-10 * (1.0 + std::abs(one.risk)));
          for (int j = 0; j < 2; ++j) {
            ASSERT_NEAR(batched[k].gradient(j), one.gradient(j),
                        1e-10 * (1.0 + std::abs(one.gradient(j))))
                << points[k].transpose() << " component " << j;
          }
          if (one.cost > 1.0) ++above;
          if (one.cost == 1.0 && one.gradient.isZero(0.0)) {
            EXPECT_EQ(batched[k].cost, 1.0);
          }
        }
        EXPECT_GT(above, 10) << toString(kind);
      }
    }
  }
  const RiskCost var(gp, makeParameters(RiskMetricKind::kValueAtRisk, RiskGradientForm::kExact));
  EXPECT_TRUE(var.evaluateCostMany({}).empty());
}

}  // namespace
}  // namespace riskplan
