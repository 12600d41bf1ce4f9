#pragma once
// The paper's risk cost as a least-squares factor at one support state (docs/math.md#risk-factor).

#include <ceres/sized_cost_function.h>

#include <memory>

#include "riskplan/factors/risk_batch.h"
#include "riskplan/gp/risk_cost.h"

namespace riskplan {

// Residual (1):  r = (f(p) − 1)/σ_risk,  p = [x, y] = q[0:2],
//   f(p) = max(exp(−γ φ(p)), 1),  φ(p) = α − r_β(ĝ(p)),
// so the cost ½(f − 1)²/σ_risk² is zero wherever the risk constraint holds. σ_risk is
// dimensionless (f is). Parameter block: x (2d) = [q; q̇]; only p enters.
// Jacobian: ∂r/∂p = ∇f/σ_risk with ∇f from RiskCost::evaluate in the form its parameters
// select. With RiskGradientForm::kConservative that "Jacobian" is the paper's conservative
// gradient, deliberately not the derivative of r (docs/math.md#risk-gradient).
// The factor reads the GP through the shared RiskCost (which shares the GP), so samples the
// owner adds between solves are seen by the next evaluation; the GP must not change during a
// solve (Ceres may evaluate residual blocks concurrently).
// With a RiskBatch (the problem's evaluation callback) and the slot it gave this factor's point,
// the factor reads the batch's value where it was prepared at this point (risk_batch.h).
template <int D>
class RiskFactor final : public ceres::SizedCostFunction<1, 2 * D> {
 public:
  // Throws std::invalid_argument for a null risk cost or σ_risk ≤ 0.
  RiskFactor(std::shared_ptr<const RiskCost> risk_cost, double sigma_risk,
             const RiskBatch* batch = nullptr, int batch_slot = -1);

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  std::shared_ptr<const RiskCost> risk_cost_;
  double inv_sigma_;
  const RiskBatch* batch_;
  int batch_slot_;
};

// (f(p) − 1)/σ_risk at p = q[0:2]; if d_residual_d_p is non-null it receives ∇f/σ_risk.
// f and ∇f come from the batch's slot where it holds p, else from risk_cost directly.
double riskResidual(const RiskCost& risk_cost, double inv_sigma_risk, const double* q,
                    double* d_residual_d_p, const RiskBatch* batch = nullptr,
                    int batch_slot = -1);

// Shared constructor checks of the risk factors.
void validateRiskFactorArguments(const std::shared_ptr<const RiskCost>& risk_cost,
                                 double sigma_risk);

extern template class RiskFactor<2>;
extern template class RiskFactor<3>;

}  // namespace riskplan
