#include "riskplan/core/format.h"
#include "riskplan/gp/risk_metric.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace riskplan {
namespace {

constexpr double kSqrtTwo = 1.41421356237309504880168872420969808;
constexpr double kInvSqrtTwoPi = 0.398942280401432677939946059934381868;

double standardNormalDensity(double x) { return kInvSqrtTwoPi * std::exp(-0.5 * x * x); }

// Φ(x) = ½ erfc(−x/√2): erfc keeps full relative accuracy deep in the lower tail, where
// 1 − ½ erfc(x/√2) would cancel.
double standardNormalCdf(double x) { return 0.5 * std::erfc(-x / kSqrtTwo); }

// Acklam's rational approximation of Φ⁻¹ (relative error < 1.2e-9) for p ∈ (0, ½], used only
// as the starting point of the Halley refinement below.
double acklamLowerHalf(double p) {
  static constexpr double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,
                                 -2.759285104469687e+02, 1.383577518672690e+02,
                                 -3.066479806614716e+01, 2.506628277459239e+00};
  static constexpr double b[] = {-5.447609879822406e+01, 1.615858368580409e+02,
                                 -1.556989798598866e+02, 6.680131188771972e+01,
                                 -1.328068155288572e+01};
  static constexpr double c[] = {-7.784894002430293e-03, -3.223964580411365e-01,
                                 -2.400758277161838e+00, -2.549732539343734e+00,
                                 4.374664141464968e+00,  2.938163982698783e+00};
  static constexpr double d[] = {7.784695709041462e-03, 3.224671290700398e-01,
                                 2.445134137142996e+00, 3.754408661907416e+00};
  constexpr double kLowRegion = 0.02425;
  if (p < kLowRegion) {
    const double q = std::sqrt(-2.0 * std::log(p));
    return (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
           ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
  }
  const double q = p - 0.5;
  const double r = q * q;
  return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
         (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0);
}

// Φ⁻¹(p) for p ∈ (0, ½]. Halley's step for Φ(x) − p = 0 (Φ' = φ, Φ'' = −xφ) is
//   u = (Φ(x) − p)/φ(x),  x ← x − u/(1 + x u/2);
// it converges cubically, so two steps from Acklam's start reach machine precision.
double quantileLowerHalf(double p) {
  double x = acklamLowerHalf(p);
  for (int step = 0; step < 2; ++step) {
    const double density = standardNormalDensity(x);
    if (!(density > 0.0)) break;  // p near the smallest subnormal: keep the rational value
    const double u = (standardNormalCdf(x) - p) / density;
    x -= u / (1.0 + 0.5 * x * u);
  }
  return x;
}

}  // namespace

RiskMetricKind parseRiskMetricKind(const std::string& name) {
  std::string lower = name;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  if (lower == "expectation") return RiskMetricKind::kExpectation;
  if (lower == "var") return RiskMetricKind::kValueAtRisk;
  if (lower == "cvar") return RiskMetricKind::kConditionalValueAtRisk;
  throw std::invalid_argument("unknown risk metric '" + name +
                              "' (expected expectation, var or cvar)");
}

std::string toString(RiskMetricKind kind) {
  switch (kind) {
    case RiskMetricKind::kExpectation:
      return "expectation";
    case RiskMetricKind::kValueAtRisk:
      return "var";
    case RiskMetricKind::kConditionalValueAtRisk:
      return "cvar";
  }
  return "unknown";
}

// For p > ½ uses Φ⁻¹(p) = −Φ⁻¹(1 − p); 1 − p is exact in floating point for p ∈ [½, 1]
// (Sterbenz), so the upper half is as accurate as the lower.
double standardNormalQuantile(double p) {
  if (!(p > 0.0 && p < 1.0)) {
    throw std::invalid_argument("standardNormalQuantile: p must lie in (0, 1), got " +
                                formatNumber(p));
  }
  return p <= 0.5 ? quantileLowerHalf(p) : -quantileLowerHalf(1.0 - p);
}

// Upper tail of Z ~ N(μ, σ²) with tail probability β, z_β = Φ⁻¹(1 − β) = −Φ⁻¹(β):
//   VaR_β = μ + z_β σ,   CVaR_β = E[Z | Z ≥ VaR_β] = μ + σ φ(z_β)/β.
RiskMetric::RiskMetric(RiskMetricKind kind, double beta) : kind_(kind), beta_(beta) {
  if (!(beta > 0.0 && beta < 1.0)) {
    throw std::invalid_argument("RiskMetric: beta must lie in (0, 1), got " + formatNumber(beta));
  }
  const double z_beta = -standardNormalQuantile(beta);
  switch (kind) {
    case RiskMetricKind::kExpectation:
      coefficient_ = 0.0;
      break;
    case RiskMetricKind::kValueAtRisk:
      coefficient_ = z_beta;
      break;
    case RiskMetricKind::kConditionalValueAtRisk:
      coefficient_ = standardNormalDensity(z_beta) / beta;
      break;
    default:
      throw std::invalid_argument("RiskMetric: unknown metric kind");
  }
}

}  // namespace riskplan
