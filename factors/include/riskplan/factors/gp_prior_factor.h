#pragma once
// Constant-velocity GP prior between consecutive support states (docs/math.md#gp-prior).

#include <ceres/sized_cost_function.h>

#include "riskplan/factors/gp_motion_model.h"

namespace riskplan {

// Residual (2d):  r = U(Δ) (Φ(Δ) x_i − x_{i+1}),  UᵀU = Q(Δ)⁻¹ (gpWhitening),
// so the cost ½‖r‖² = ½ eᵀQ(Δ)⁻¹e is the GP prior's negative log density (up to a constant).
// Parameter blocks: x_i (2d), x_{i+1} (2d), each [q; q̇] in m, rad, m/s, rad/s.
// Jacobians are constant: ∂r/∂x_i = U Φ(Δ), ∂r/∂x_{i+1} = −U.
// D = configuration dimension (2 point robot, 3 car).
template <int D>
class GpPriorFactor final : public ceres::SizedCostFunction<2 * D, 2 * D, 2 * D> {
 public:
  // Throws std::invalid_argument for dt_s ≤ 0 or a Qc that is not SPD.
  explicit GpPriorFactor(double dt_s, const ConfigMatrix<D>& qc = ConfigMatrix<D>::Identity());

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

  // r = U (Φ(Δ) x_i − x_{i+1}), shared with the autodiff twin in the tests.
  template <typename T>
  static void residual(const StateMatrix<D>& whitening, double dt_s, const T* x_i, const T* x_next,
                       T* r) {
    T e[2 * D];
    for (int j = 0; j < D; ++j) {
      e[j] = x_i[j] + dt_s * x_i[D + j] - x_next[j];
      e[D + j] = x_i[D + j] - x_next[D + j];
    }
    for (int row = 0; row < 2 * D; ++row) {
      r[row] = T(0.0);
      for (int col = row; col < 2 * D; ++col) r[row] += whitening(row, col) * e[col];
    }
  }

  double dt() const { return dt_s_; }
  const StateMatrix<D>& whitening() const { return whitening_; }

 private:
  double dt_s_;
  StateMatrix<D> whitening_;                                         // U
  Eigen::Matrix<double, 2 * D, 2 * D, Eigen::RowMajor> j_r_x_i_;     // U Φ(Δ)
  Eigen::Matrix<double, 2 * D, 2 * D, Eigen::RowMajor> j_r_x_next_;  // −U
};

extern template class GpPriorFactor<2>;
extern template class GpPriorFactor<3>;

}  // namespace riskplan
