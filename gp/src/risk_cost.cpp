#include "riskplan/gp/risk_cost.h"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace riskplan {
namespace {

// f = exp(γ(r − α)) for r > α. The exponent is clamped at kMaxExponent so f stays finite
// (e^50 ≈ 5e21; with γ = 0.1 that is r − α = 500 hazard units, far beyond any physical hazard).
// Where the clamp is active f is constant, and the gradient reported is its true derivative,
// zero, so value and gradient stay consistent for the optimiser's derivative checks.
constexpr double kMaxExponent = 50.0;

std::string formatDouble(double value) {
  std::ostringstream out;
  out.precision(17);
  out << value;
  return out.str();
}

double validatedGamma(double gamma) {
  if (!(gamma > 0.0) || !std::isfinite(gamma)) {
    throw std::invalid_argument("RiskCost: gamma must be positive and finite, got " +
                                formatDouble(gamma));
  }
  return gamma;
}

}  // namespace

RiskCost::RiskCost(std::shared_ptr<const GaussianProcess> gp, RiskCostParameters parameters)
    : gp_(std::move(gp)), parameters_(parameters), metric_(parameters.metric, parameters.beta) {
  if (gp_ == nullptr) throw std::invalid_argument("RiskCost: gp must not be null");
  validatedGamma(parameters_.gamma);
  if (!std::isfinite(parameters_.alpha)) {
    throw std::invalid_argument("RiskCost: alpha must be finite, got " +
                                formatDouble(parameters_.alpha));
  }
}

// φ = α − r, r = μ + c_β σ, f = max(exp(−γφ), 1). Where φ < 0 (and below the clamp):
//   exact:        ∇f = γ f (∇μ + c_β ∇σ)
//   conservative: (∇f)_j = γ f (∂μ/∂x_j + c_β sqrt(Cov[∂g/∂x]_jj))   (REFERENCE.md §8)
// and ∇f = 0 where φ ≥ 0 (f ≡ 1 there; at φ = 0 the one-sided zero is taken).
RiskCostValue RiskCost::evaluate(const Eigen::Vector2d& x, bool with_gradient) const {
  const bool conservative = parameters_.gradient_form == RiskGradientForm::kConservative;
  Eigen::Matrix2d gradient_covariance;
  const GpPrediction prediction = (with_gradient && conservative)
                                      ? gp_->predictWithGradientCovariance(x, &gradient_covariance)
                                      : gp_->predict(x, with_gradient);

  RiskCostValue out;
  out.risk = metric_.value(prediction.mean, prediction.stddev);
  out.phi = parameters_.alpha - out.risk;
  const double exponent = -parameters_.gamma * out.phi;
  if (!(exponent > 0.0)) return out;  // cost 1, gradient 0
  if (exponent >= kMaxExponent) {
    out.cost = std::exp(kMaxExponent);
    return out;
  }
  out.cost = std::exp(exponent);
  if (!with_gradient) return out;

  const double c = metric_.coefficient();
  Eigen::Vector2d d_risk;
  if (conservative) {
    for (int j = 0; j < 2; ++j) {
      d_risk(j) = prediction.d_mean(j) + c * std::sqrt(std::max(gradient_covariance(j, j), 0.0));
    }
  } else {
    d_risk = prediction.d_mean + c * prediction.d_stddev;
  }
  out.gradient = parameters_.gamma * out.cost * d_risk;
  return out;
}

double RiskCost::risk(const Eigen::Vector2d& x) const {
  const GpPrediction prediction = gp_->predict(x, false);
  return metric_.value(prediction.mean, prediction.stddev);
}

}  // namespace riskplan
