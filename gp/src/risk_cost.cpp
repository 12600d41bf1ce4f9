#include "riskplan/core/format.h"
#include "riskplan/gp/risk_cost.h"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace riskplan {
namespace {

// f = exp(u), u = γ(r − α) > 0. Beyond u = kLinearFrom the exponential is continued by its
// tangent, f = e^c (1 + u − c): value and slope are continuous, f stays finite and increasing
// for any finite risk, and the gradient never vanishes deep inside a hazard (a hard clamp would
// leave a plan stuck there with no direction out). e^10 ≈ 2.2e4; with the paper's γ = 0.1 the
// switch is at r − α = 100 hazard units, so ordinary use sees the pure exponential. Without it,
// γ = 0.5 and r − α = 60 give f ≈ 1e13 and residuals that wreck the optimiser's conditioning.
constexpr double kLinearFrom = 10.0;

double validatedGamma(double gamma) {
  if (!(gamma > 0.0) || !std::isfinite(gamma)) {
    throw std::invalid_argument("RiskCost: gamma must be positive and finite, got " +
                                formatNumber(gamma));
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
                                formatNumber(parameters_.alpha));
  }
}

// φ = α − r, r = μ + c_β σ, f = max(exp(−γφ), 1). Where φ < 0 (on the exponential part; on
// the tangent part f is replaced by the constant e^c in these formulas):
//   exact:        ∇f = γ f (∇μ + c_β ∇σ)
//   conservative: (∇f)_j = γ f (∂μ/∂x_j + c_β sqrt(Cov[∂g/∂x]_jj))   (docs/math.md#risk-gradient)
// and ∇f = 0 where φ ≥ 0 (f ≡ 1 there; at φ = 0 the one-sided zero is taken).
RiskCostValue RiskCost::evaluate(const Eigen::Vector2d& x, bool with_gradient) const {
  const bool conservative = parameters_.gradient_form == RiskGradientForm::kConservative;
  Eigen::Matrix2d gradient_covariance = Eigen::Matrix2d::Zero();
  const GpPrediction prediction = (with_gradient && conservative)
                                      ? gp_->predictWithGradientCovariance(x, &gradient_covariance)
                                      : gp_->predict(x, with_gradient);
  return fromPrediction(prediction, gradient_covariance, with_gradient);
}

RiskCostValue RiskCost::fromPrediction(const GpPrediction& prediction,
                                       const Eigen::Matrix2d& gradient_covariance,
                                       bool with_gradient) const {
  const bool conservative = parameters_.gradient_form == RiskGradientForm::kConservative;
  RiskCostValue out;
  out.risk = metric_.value(prediction.mean, prediction.stddev);
  out.phi = parameters_.alpha - out.risk;
  const double exponent = -parameters_.gamma * out.phi;
  if (!(exponent > 0.0)) return out;  // cost 1, gradient 0
  const bool linear = exponent > kLinearFrom;
  // df/du: f itself on the exponential part, the constant e^c on the tangent.
  const double d_cost_d_exponent = std::exp(linear ? kLinearFrom : exponent);
  out.cost = linear ? d_cost_d_exponent * (1.0 + exponent - kLinearFrom) : d_cost_d_exponent;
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
  out.gradient = parameters_.gamma * d_cost_d_exponent * d_risk;
  return out;
}

double RiskCost::riskUpperBound(const Eigen::Vector2d& x) const {
  const double prior_sd = std::sqrt(gp_->hyperparameters().signal_variance);
  return gp_->predictMean(x) + std::max(metric_.coefficient(), 0.0) * prior_sd;
}

bool RiskCost::skippable(const Eigen::Vector2d& x, RiskCostValue& out) const {
  const double bound = riskUpperBound(x);
  if (bound > parameters_.alpha) return false;
  out = RiskCostValue{};  // cost 1, gradient 0: what evaluate() returns wherever r_β ≤ α
  out.risk = bound;
  out.phi = parameters_.alpha - bound;
  return true;
}

RiskCostValue RiskCost::evaluateCost(const Eigen::Vector2d& x, bool with_gradient) const {
  RiskCostValue out;
  if (skippable(x, out)) return out;
  return evaluate(x, with_gradient);
}

std::vector<RiskCostValue> RiskCost::evaluateCostMany(const std::vector<Eigen::Vector2d>& xs,
                                                      bool with_gradient) const {
  std::vector<RiskCostValue> out(xs.size());
  std::vector<std::size_t> unsettled;  // indices the skip rule cannot settle
  std::vector<Eigen::Vector2d> points;
  for (std::size_t k = 0; k < xs.size(); ++k) {
    if (!skippable(xs[k], out[k])) {
      unsettled.push_back(k);
      points.push_back(xs[k]);
    }
  }
  if (points.empty()) return out;
  const bool conservative = parameters_.gradient_form == RiskGradientForm::kConservative;
  std::vector<Eigen::Matrix2d> gradient_covariances;
  const std::vector<GpPrediction> predictions = gp_->predictMany(
      points, with_gradient, (with_gradient && conservative) ? &gradient_covariances : nullptr);
  for (std::size_t j = 0; j < unsettled.size(); ++j) {
    out[unsettled[j]] = fromPrediction(
        predictions[j],
        gradient_covariances.empty() ? Eigen::Matrix2d::Zero().eval() : gradient_covariances[j],
        with_gradient);
  }
  return out;
}

double RiskCost::risk(const Eigen::Vector2d& x) const {
  const GpPrediction prediction = gp_->predict(x, false);
  return metric_.value(prediction.mean, prediction.stddev);
}

}  // namespace riskplan
