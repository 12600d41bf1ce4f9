#pragma once
// Risk metrics over a Gaussian Z ~ N(μ, σ²), upper tail (docs/math.md#risk-metrics).
// β is the tail probability: β = 0.05 is the 95 % level. Every metric here is linear in
// (μ, σ): r = μ + c_β σ, so ∂r/∂μ = 1 and ∂r/∂σ = c_β.

#include <string>

namespace riskplan {

enum class RiskMetricKind { kExpectation, kValueAtRisk, kConditionalValueAtRisk };

// "expectation", "var", "cvar" (case-insensitive); throws std::invalid_argument otherwise.
RiskMetricKind parseRiskMetricKind(const std::string& name);
std::string toString(RiskMetricKind kind);

// Φ⁻¹(p) for p ∈ (0, 1), accurate to ~1e-15 (rational start, Halley refinement).
double standardNormalQuantile(double p);

class RiskMetric {
 public:
  // β ∈ (0, 1) or std::invalid_argument (β is unused, but still checked, for the expectation).
  RiskMetric(RiskMetricKind kind, double beta);

  double value(double mean, double stddev) const { return mean + coefficient_ * stddev; }
  double dValueDMean() const { return 1.0; }
  double dValueDStddev() const { return coefficient_; }
  // c_β: 0 (expectation), z_β (VaR), φ(z_β)/β (CVaR).
  double coefficient() const { return coefficient_; }
  RiskMetricKind kind() const { return kind_; }
  double beta() const { return beta_; }

 private:
  RiskMetricKind kind_;
  double beta_;
  double coefficient_;
};

}  // namespace riskplan
