#pragma once
// Soft prior on one support state (start/goal as priors instead of constant blocks).

#include <ceres/sized_cost_function.h>

#include "riskplan/factors/gp_motion_model.h"

namespace riskplan {

// Residual (2d):  r_j = (x_j − x̄_j)/σ_j, diagonal weighting, cost ½‖r‖².
// Parameter block: x (2d) = [q; q̇] in m, rad, m/s, rad/s; σ_j in the same units.
// Jacobian ∂r/∂x = diag(1/σ). GPMP2 uses σ = 1e-4 for start and goal; the optimiser here
// prefers constant parameter blocks (exact, no ill-conditioning), this factor is for users
// who want a soft end point.
template <int D>
class StatePriorFactor final : public ceres::SizedCostFunction<2 * D, 2 * D> {
 public:
  // Throws std::invalid_argument for a non-finite mean or a σ that is not positive.
  StatePriorFactor(const StateVector<D>& mean, double sigma);
  StatePriorFactor(const StateVector<D>& mean, const StateVector<D>& sigmas);

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

  const StateVector<D>& mean() const { return mean_; }

 private:
  StateVector<D> mean_;
  StateVector<D> inv_sigma_;
};

extern template class StatePriorFactor<2>;
extern template class StatePriorFactor<3>;

}  // namespace riskplan
