#pragma once
// Soft speed limit on the planar velocity of one support state.

#include <ceres/sized_cost_function.h>

#include <cmath>

namespace riskplan {

// Residual (1):  r = max(0, |[ẋ, ẏ]| − v_max)/σ_v, so the cost is zero up to the limit.
// Parameter block: x (2d) = [q; q̇]; only the planar velocity [ẋ, ẏ] = x[d], x[d+1] enters
// (m/s; the car's θ̇ is not limited). v_max and σ_v in m/s.
// Jacobian: [ẋ, ẏ]ᵀ/(|v| σ_v) above the limit, zero below; |v| = 0 is always below the limit
// (v_max > 0), so the division is never at zero.
template <int D>
class VelocityLimitFactor final : public ceres::SizedCostFunction<1, 2 * D> {
 public:
  // Throws std::invalid_argument for v_max ≤ 0 or σ_v ≤ 0.
  VelocityLimitFactor(double max_speed_mps, double sigma_mps);

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

  // max(0, |v| − v_max)/σ_v, shared with the autodiff twin in the tests.
  template <typename T>
  static T excessSpeed(const T* x, double max_speed_mps, double inv_sigma) {
    using std::sqrt;
    const T speed_squared = x[D] * x[D] + x[D + 1] * x[D + 1];
    if (!(speed_squared > T(max_speed_mps * max_speed_mps))) return T(0.0);
    return (sqrt(speed_squared) - max_speed_mps) * inv_sigma;
  }

 private:
  double max_speed_mps_;
  double inv_sigma_;
};

extern template class VelocityLimitFactor<2>;
extern template class VelocityLimitFactor<3>;

}  // namespace riskplan
