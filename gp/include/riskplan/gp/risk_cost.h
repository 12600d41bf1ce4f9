#pragma once
// The paper's risk cost (docs/math.md#risk-cost): φ(x) = α − r_β(ĝ(x)), f(x) = max(exp(−γφ), 1).

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "riskplan/gp/gaussian_process.h"
#include "riskplan/gp/risk_metric.h"

namespace riskplan {

enum class RiskGradientForm {
  kExact,         // ∇f = γ f (∇μ + c_β ∇σ) where φ < 0
  kConservative,  // the paper's: ∇f = γ f r_β(∂ĝ/∂x), component j: ∇μ_j + c_β sqrt(Cov[∂g/∂x]_jj)
};

struct RiskCostParameters {
  RiskMetricKind metric = RiskMetricKind::kConditionalValueAtRisk;
  double beta = 0.05;   // tail probability
  double alpha = 30.0;  // hazard threshold, hazard units
  double gamma = 0.1;   // penalty rate, 1/hazard units
  RiskGradientForm gradient_form = RiskGradientForm::kExact;
};

struct RiskCostValue {
  double risk = 0.0;  // r_β(ĝ(x))
  double phi = 0.0;   // α − r
  double cost = 1.0;  // f ≥ 1
  Eigen::Vector2d gradient = Eigen::Vector2d::Zero();  // ∇f in the selected form
};

// Reads the GP through a shared handle: every evaluation sees the GP's current samples.
// risk and φ in hazard units, f (cost) dimensionless, gradients per m. Copies share the GP.
// Thread safety as the GP's const calls: concurrent evaluations are safe while nobody modifies
// the GP (so the owner adds samples between solves, never during one).
class RiskCost {
 public:
  // Throws std::invalid_argument for a null GP, β ∉ (0,1), γ ≤ 0 or non-finite α.
  RiskCost(std::shared_ptr<const GaussianProcess> gp, RiskCostParameters parameters);

  RiskCostValue evaluate(const Eigen::Vector2d& x, bool with_gradient = true) const;
  double risk(const Eigen::Vector2d& x) const;  // r_β(ĝ(x)) only
  // r̄ = μ(x) + max(c_β, 0)·s_f ≥ risk(x), from the O(n) mean alone (σ ≤ s_f; math.md#risk-skip).
  double riskUpperBound(const Eigen::Vector2d& x) const;

  // f and ∇f exactly as evaluate() gives them, skipping the posterior variance where it cannot
  // matter (docs/math.md#risk-skip): σ ≤ s_f, so r_β ≤ r̄ = μ + max(c_β, 0)·s_f, and where
  // r̄ ≤ α the cost is 1 and the gradient 0 from the O(n) mean alone. There the returned risk
  // and φ are the bound's, r̄ and α − r̄; elsewhere every field is evaluate()'s.
  RiskCostValue evaluateCost(const Eigen::Vector2d& x, bool with_gradient = true) const;

  // evaluateCost at every x_k: the same skip rule point by point (so the same points are
  // skipped, with the same bits), then one batched posterior (GaussianProcess::predictMany) for
  // the points it cannot settle. Equal to evaluateCost up to rounding (docs/math.md#risk-batch).
  std::vector<RiskCostValue> evaluateCostMany(const std::vector<Eigen::Vector2d>& xs,
                                              bool with_gradient = true) const;

  const RiskCostParameters& parameters() const { return parameters_; }
  const RiskMetric& metric() const { return metric_; }
  const GaussianProcess& gp() const { return *gp_; }
  std::shared_ptr<const GaussianProcess> gpHandle() const { return gp_; }

 private:
  // True, with `out` the bound's value, where the skip rule settles x (math.md#risk-skip).
  bool skippable(const Eigen::Vector2d& x, RiskCostValue& out) const;
  // f and ∇f from a posterior (gradient_covariance read only for the conservative form).
  RiskCostValue fromPrediction(const GpPrediction& prediction,
                               const Eigen::Matrix2d& gradient_covariance,
                               bool with_gradient) const;

  std::shared_ptr<const GaussianProcess> gp_;
  RiskCostParameters parameters_;
  RiskMetric metric_;
};

}  // namespace riskplan
