#include "riskplan/factors/interpolated_risk_factor.h"

#include <cmath>

#include "riskplan/factors/risk_factor.h"

namespace riskplan {

template <int D>
InterpolatedRiskFactor<D>::InterpolatedRiskFactor(std::shared_ptr<const RiskCost> risk_cost,
                                                  double sigma_risk, double dt_s, double tau_s,
                                                  const RiskBatch* batch, int batch_slot)
    : risk_cost_(std::move(risk_cost)),
      inv_sigma_(1.0 / sigma_risk),
      coefficients_(gpInterpolationCoefficients(tau_s, dt_s)),
      batch_(batch),
      batch_slot_(batch_slot) {
  validateRiskFactorArguments(risk_cost_, sigma_risk);
}

template <int D>
bool InterpolatedRiskFactor<D>::Evaluate(double const* const* parameters, double* residuals,
                                         double** jacobians) const {
  const GpInterpolationCoefficients& c = coefficients_;
  double q_tau[D];
  gpInterpolateConfiguration(c, D, parameters[0], parameters[1], q_tau);
  const bool want_jacobian =
      jacobians != nullptr && (jacobians[0] != nullptr || jacobians[1] != nullptr);
  double d_residual_d_q[D] = {};  // only p = q[0:2] enters
  residuals[0] = riskResidual(*risk_cost_, inv_sigma_, q_tau,
                              want_jacobian ? d_residual_d_q : nullptr, batch_, batch_slot_);
  if (want_jacobian) {
    gpChainConfigurationJacobian(c, D, d_residual_d_q, jacobians[0], jacobians[1]);
  }
  return std::isfinite(residuals[0]);
}

template class InterpolatedRiskFactor<2>;
template class InterpolatedRiskFactor<3>;

}  // namespace riskplan
