#pragma once
// Soft turn-rate limit of the car-like robot on one state (docs/math.md#nonholonomic).

#include <ceres/sized_cost_function.h>

#include <cmath>

namespace riskplan {

// Residual (1):  r = max(0, |θ̇| − ω_max)/σ_ω, zero up to the limit, so the plan's heading turns
// no faster than the tracker's yaw rate (the plan check refuses |θ̇| over 1.25 ω_max).
// Parameter block: x (6) = [x, y, θ, ẋ, ẏ, θ̇] in m, rad, m/s, rad/s; ω_max and σ_ω in rad/s.
// Jacobian: ∂r/∂θ̇ = sign(θ̇)/σ_ω above the limit, zero elsewhere.
class YawRateLimitFactor final : public ceres::SizedCostFunction<1, 6> {
 public:
  // Throws std::invalid_argument for ω_max ≤ 0 or σ_ω ≤ 0.
  YawRateLimitFactor(double max_turn_rate_radps, double sigma_radps);

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

  // max(0, |θ̇| − ω_max)/σ_ω, shared with the autodiff twin in the tests.
  template <typename T>
  static T excessTurnRate(const T* x, double max_turn_rate_radps, double inv_sigma) {
    const T rate = x[5] < T(0.0) ? -x[5] : x[5];
    if (!(rate > T(max_turn_rate_radps))) return T(0.0);
    return (rate - max_turn_rate_radps) * inv_sigma;
  }

 private:
  double max_turn_rate_radps_;
  double inv_sigma_;
};

}  // namespace riskplan
