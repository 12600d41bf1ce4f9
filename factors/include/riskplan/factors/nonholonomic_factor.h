#pragma once
// "No sideways sliding" constraint of the car-like robot (docs/math.md#nonholonomic).

#include <ceres/sized_cost_function.h>

#include <cmath>

namespace riskplan {

// Residual (1):  r = (ẏ cos θ − ẋ sin θ)/σ_nh, the world-frame velocity's component along
// the body's lateral axis (m/s), zero when the car moves along its heading (either way).
// Parameter block: x (6) = [x, y, θ, ẋ, ẏ, θ̇] in m, rad, m/s, rad/s. σ_nh in m/s (≈ 1e-3).
// Jacobian: ∂e/∂θ = −(ẏ sin θ + ẋ cos θ), ∂e/∂[ẋ, ẏ] = [−sin θ, cos θ], zero elsewhere.
class NonholonomicFactor final : public ceres::SizedCostFunction<1, 6> {
 public:
  // Throws std::invalid_argument for σ_nh ≤ 0.
  explicit NonholonomicFactor(double sigma_nh);

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

  // e = ẏ cos θ − ẋ sin θ (unweighted), shared with the autodiff twin in the tests.
  template <typename T>
  static T lateralVelocity(const T* x) {
    using std::cos;
    using std::sin;
    return x[4] * cos(x[2]) - x[3] * sin(x[2]);
  }

 private:
  double inv_sigma_;
};

}  // namespace riskplan
