#include "riskplan/factors/risk_factor.h"
#include "riskplan/core/format.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace riskplan {

double riskResidual(const RiskCost& risk_cost, double inv_sigma_risk, const double* q,
                    double* d_residual_d_p) {
  // f and ∇f only: the variance is skipped where the prior bound keeps f at 1 (math.md#risk-skip).
  const RiskCostValue value =
      risk_cost.evaluateCost(Eigen::Vector2d(q[0], q[1]), d_residual_d_p != nullptr);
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
RiskFactor<D>::RiskFactor(std::shared_ptr<const RiskCost> risk_cost, double sigma_risk)
    : risk_cost_(std::move(risk_cost)), inv_sigma_(1.0 / sigma_risk) {
  validateRiskFactorArguments(risk_cost_, sigma_risk);
}

template <int D>
bool RiskFactor<D>::Evaluate(double const* const* parameters, double* residuals,
                             double** jacobians) const {
  double* jacobian = jacobians != nullptr ? jacobians[0] : nullptr;
  residuals[0] = riskResidual(*risk_cost_, inv_sigma_, parameters[0], jacobian);
  if (jacobian != nullptr) std::fill_n(jacobian + 2, 2 * D - 2, 0.0);
  return std::isfinite(residuals[0]);
}

template class RiskFactor<2>;
template class RiskFactor<3>;

}  // namespace riskplan
