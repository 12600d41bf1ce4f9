#pragma once
// Risk cost at a GP-interpolated state between two support states
// (docs/math.md#gp-interpolation, #risk-factor), so narrow hazard peaks cannot slip between
// support states.

#include <ceres/sized_cost_function.h>

#include <memory>

#include "riskplan/factors/gp_motion_model.h"
#include "riskplan/factors/risk_batch.h"
#include "riskplan/gp/risk_cost.h"

namespace riskplan {

// Residual (1):  r = (f(p(τ)) − 1)/σ_risk, f as in RiskFactor, p(τ) the first two entries of
//   x(τ) = Λ(τ) x_i + Ψ(τ) x_{i+1}.
// Parameter blocks: x_i (2d), x_{i+1} (2d). Chain rule:
//   ∂r/∂x_i = ∂r/∂q · [λ_qq I, λ_qv I],  ∂r/∂x_{i+1} = ∂r/∂q · [ψ_qq I, ψ_qv I],
// with ∂r/∂q = [∇f/σ_risk, 0] in the gradient form RiskCost's parameters select (see
// RiskFactor about the conservative form). τ ∈ [0, Δ] s from t_i. A batch and slot as in
// RiskFactor (the slot registered with RiskBatch::addInterpolatedPoint and this Δ, τ).
template <int D>
class InterpolatedRiskFactor final : public ceres::SizedCostFunction<1, 2 * D, 2 * D> {
 public:
  // Throws std::invalid_argument as RiskFactor, and unless Δ > 0 and 0 ≤ τ ≤ Δ.
  InterpolatedRiskFactor(std::shared_ptr<const RiskCost> risk_cost, double sigma_risk, double dt_s,
                         double tau_s, const RiskBatch* batch = nullptr, int batch_slot = -1);

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  std::shared_ptr<const RiskCost> risk_cost_;
  double inv_sigma_;
  GpInterpolationCoefficients coefficients_;
  const RiskBatch* batch_;
  int batch_slot_;
};

extern template class InterpolatedRiskFactor<2>;
extern template class InterpolatedRiskFactor<3>;

}  // namespace riskplan
