#include "riskplan/factors/risk_factor.h"
#include "riskplan/core/format.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace riskplan {

double riskResidual(const RiskCost& risk_cost, double inv_sigma_risk, const double* q,
                    double* d_residual_d_p, const RiskBatch* batch, int batch_slot) {
  // f and ∇f only: the variance is skipped where the prior bound keeps f at 1 (math.md#risk-skip).
  const Eigen::Vector2d p(q[0], q[1]);
  const bool with_gradient = d_residual_d_p != nullptr;
  const RiskCostValue* prepared =
      batch != nullptr ? batch->lookup(batch_slot, p, with_gradient) : nullptr;
  const RiskCostValue value =
      prepared != nullptr ? *prepared : risk_cost.evaluateCost(p, with_gradient);
  if (d_residual_d_p != nullptr) {
    d_residual_d_p[0] = inv_sigma_risk * value.gradient.x();
    d_residual_d_p[1] = inv_sigma_risk * value.gradient.y();
  }
  return inv_sigma_risk * (value.cost - 1.0);
}

void validateRiskFactorArguments(const std::shared_ptr<const RiskCost>& risk_cost,
                                 double sigma_risk) {
  if (risk_cost == nullptr) throw std::invalid_argument("risk factor: risk_cost is null");
  if (!(sigma_risk > 0.0) || !std::isfinite(sigma_risk)) {
    throw std::invalid_argument("risk factor: sigma_risk = " + formatNumber(sigma_risk) +
                                " must be positive");
  }
}

template <int D>
RiskFactor<D>::RiskFactor(std::shared_ptr<const RiskCost> risk_cost, double sigma_risk,
                          const RiskBatch* batch, int batch_slot)
    : risk_cost_(std::move(risk_cost)),
      inv_sigma_(1.0 / sigma_risk),
      batch_(batch),
      batch_slot_(batch_slot) {
  validateRiskFactorArguments(risk_cost_, sigma_risk);
}

template <int D>
bool RiskFactor<D>::Evaluate(double const* const* parameters, double* residuals,
                             double** jacobians) const {
  double* jacobian = jacobians != nullptr ? jacobians[0] : nullptr;
  residuals[0] =
      riskResidual(*risk_cost_, inv_sigma_, parameters[0], jacobian, batch_, batch_slot_);
  if (jacobian != nullptr) std::fill_n(jacobian + 2, 2 * D - 2, 0.0);
  return std::isfinite(residuals[0]);
}

template class RiskFactor<2>;
template class RiskFactor<3>;

}  // namespace riskplan
