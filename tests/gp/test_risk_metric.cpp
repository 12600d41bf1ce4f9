#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

#include "riskplan/gp/risk_metric.h"

namespace riskplan {
namespace {

constexpr double kTableTolerance = 1e-4;       // docs/math.md#risk-metrics prints 4 decimals
constexpr double kRoundTripTolerance = 1e-12;  // relative, on Φ(Φ⁻¹(p)) = p

double standardNormalCdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

struct TableRow {
  double beta;
  double z_beta;
  double cvar_coefficient;
};

// docs/math.md#risk-metrics.
const std::vector<TableRow> kReferenceTable = {{0.01, 2.3263, 2.6652},
                                               {0.05, 1.6449, 2.0627},
                                               {0.10, 1.2816, 1.7550},
                                               {0.20, 0.8416, 1.3998},
                                               {0.50, 0.0000, 0.7979}};

TEST(StandardNormalQuantile, MatchesReferenceTable) {
  for (const TableRow& row : kReferenceTable) {
    EXPECT_NEAR(standardNormalQuantile(1.0 - row.beta), row.z_beta, kTableTolerance) << row.beta;
    EXPECT_NEAR(standardNormalQuantile(row.beta), -row.z_beta, kTableTolerance) << row.beta;
  }
  // Well-known values to more digits.
  EXPECT_NEAR(standardNormalQuantile(0.975), 1.959963984540054, 1e-14);
  EXPECT_NEAR(standardNormalQuantile(0.5), 0.0, 1e-15);
  EXPECT_NEAR(standardNormalQuantile(0.8413447460685429), 1.0, 1e-13);
}

TEST(StandardNormalQuantile, RoundTripsThroughErfc) {
  std::vector<double> probabilities = {
      1e-300, 1e-100, 1e-20, 1e-10, 1e-6, 1e-3, 0.01, 0.02425, 0.05, 0.1,   0.2,      0.3,
      0.4,    0.49,   0.5,   0.51,  0.7,  0.9,  0.95, 0.97575, 0.99, 0.999, 1 - 1e-6, 1 - 1e-10};
  for (int i = 1; i < 1000; ++i) probabilities.push_back(i / 1000.0);
  for (const double p : probabilities) {
    const double x = standardNormalQuantile(p);
    ASSERT_TRUE(std::isfinite(x)) << p;
    // Lower half: relative to p; upper half: relative to the tail 1 − p (the harder target).
    if (p <= 0.5) {
      EXPECT_NEAR(standardNormalCdf(x), p, kRoundTripTolerance * p) << p;
    } else {
      EXPECT_NEAR(0.5 * std::erfc(x / std::sqrt(2.0)), 1.0 - p, kRoundTripTolerance * (1.0 - p))
          << p;
    }
  }
}

TEST(StandardNormalQuantile, RejectsOutsideOpenUnitInterval) {
  for (const double p : {0.0, 1.0, -0.1, 1.1, std::numeric_limits<double>::quiet_NaN(),
                         std::numeric_limits<double>::infinity()}) {
    EXPECT_THROW(standardNormalQuantile(p), std::invalid_argument) << p;
  }
}

TEST(RiskMetric, CoefficientsMatchReferenceTable) {
  for (const TableRow& row : kReferenceTable) {
    EXPECT_EQ(RiskMetric(RiskMetricKind::kExpectation, row.beta).coefficient(), 0.0);
    EXPECT_NEAR(RiskMetric(RiskMetricKind::kValueAtRisk, row.beta).coefficient(), row.z_beta,
                kTableTolerance);
    EXPECT_NEAR(RiskMetric(RiskMetricKind::kConditionalValueAtRisk, row.beta).coefficient(),
                row.cvar_coefficient, kTableTolerance);
  }
}

TEST(RiskMetric, ValueIsLinearInMeanAndStddev) {
  const RiskMetric cvar(RiskMetricKind::kConditionalValueAtRisk, 0.05);
  EXPECT_NEAR(cvar.value(10.0, 2.0), 10.0 + 2.0 * 2.0627, 2.0 * kTableTolerance);
  EXPECT_EQ(cvar.dValueDMean(), 1.0);
  EXPECT_EQ(cvar.dValueDStddev(), cvar.coefficient());
  EXPECT_EQ(cvar.beta(), 0.05);
  EXPECT_EQ(cvar.kind(), RiskMetricKind::kConditionalValueAtRisk);
}

TEST(RiskMetric, OrderingExpectationVarCvar) {
  constexpr double kMean = 12.0;
  constexpr double kStddev = 3.0;
  for (const double beta : {0.001, 0.01, 0.05, 0.1, 0.2, 0.3, 0.49}) {
    const double mean = RiskMetric(RiskMetricKind::kExpectation, beta).value(kMean, kStddev);
    const double var = RiskMetric(RiskMetricKind::kValueAtRisk, beta).value(kMean, kStddev);
    const double cvar =
        RiskMetric(RiskMetricKind::kConditionalValueAtRisk, beta).value(kMean, kStddev);
    EXPECT_EQ(mean, kMean);
    EXPECT_LT(mean, var) << beta;
    EXPECT_LT(var, cvar) << beta;
  }
  // Smaller β is more conservative.
  EXPECT_GT(RiskMetric(RiskMetricKind::kConditionalValueAtRisk, 0.01).coefficient(),
            RiskMetric(RiskMetricKind::kConditionalValueAtRisk, 0.05).coefficient());
}

// VaR_β is the (1 − β) quantile of Z ~ N(μ, σ²), CVaR_β the mean of the samples at or above it.
// With N = 2e6 and σ = 1 the standard errors are ≤ 2.6e-3 (VaR, β = 0.01) and ≤ 2.5e-3
// (CVaR, β = 0.01), so kMonteCarloTolerance = 0.01 is ≥ 3.8 standard errors.
TEST(RiskMetric, MatchesMonteCarlo) {
  constexpr int kSamples = 2000000;
  constexpr double kMean = 3.0;
  constexpr double kStddev = 1.0;
  constexpr double kMonteCarloTolerance = 0.01;
  std::mt19937_64 rng(20240607);
  std::normal_distribution<double> normal(kMean, kStddev);
  std::vector<double> samples(kSamples);
  for (double& s : samples) s = normal(rng);
  std::sort(samples.begin(), samples.end());

  for (const double beta : {0.01, 0.05, 0.2}) {
    const std::size_t tail_start = static_cast<std::size_t>(std::floor((1.0 - beta) * kSamples));
    const double empirical_var = samples[tail_start];
    double tail_sum = 0.0;
    for (std::size_t i = tail_start; i < samples.size(); ++i) tail_sum += samples[i];
    const double empirical_cvar = tail_sum / static_cast<double>(samples.size() - tail_start);

    EXPECT_NEAR(RiskMetric(RiskMetricKind::kValueAtRisk, beta).value(kMean, kStddev), empirical_var,
                kMonteCarloTolerance)
        << beta;
    EXPECT_NEAR(RiskMetric(RiskMetricKind::kConditionalValueAtRisk, beta).value(kMean, kStddev),
                empirical_cvar, kMonteCarloTolerance)
        << beta;
  }
}

TEST(RiskMetric, RejectsBetaOutsideOpenUnitInterval) {
  for (const RiskMetricKind kind : {RiskMetricKind::kExpectation, RiskMetricKind::kValueAtRisk,
                                    RiskMetricKind::kConditionalValueAtRisk}) {
    for (const double beta : {0.0, 1.0, -0.05, 1.5, std::numeric_limits<double>::quiet_NaN()}) {
      EXPECT_THROW(RiskMetric(kind, beta), std::invalid_argument) << toString(kind) << " " << beta;
    }
  }
}

TEST(RiskMetricKind, ParsesAndPrints) {
  EXPECT_EQ(parseRiskMetricKind("expectation"), RiskMetricKind::kExpectation);
  EXPECT_EQ(parseRiskMetricKind("VaR"), RiskMetricKind::kValueAtRisk);
  EXPECT_EQ(parseRiskMetricKind("CVAR"), RiskMetricKind::kConditionalValueAtRisk);
  for (const RiskMetricKind kind : {RiskMetricKind::kExpectation, RiskMetricKind::kValueAtRisk,
                                    RiskMetricKind::kConditionalValueAtRisk}) {
    EXPECT_EQ(parseRiskMetricKind(toString(kind)), kind);
  }
  EXPECT_THROW(parseRiskMetricKind("mean"), std::invalid_argument);
  EXPECT_THROW(parseRiskMetricKind(""), std::invalid_argument);
  EXPECT_THROW(parseRiskMetricKind("cvar "), std::invalid_argument);
}

}  // namespace
}  // namespace riskplan
