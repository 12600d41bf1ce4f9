#pragma once
// Obstacle hinge cost at a GP-interpolated state between two support states
// (docs/math.md#gp-interpolation, #obstacle-hinge), so thin obstacles cannot slip between
// support states.

#include <ceres/cost_function.h>

#include "riskplan/core/robot_model.h"
#include "riskplan/core/signed_distance_field.h"
#include "riskplan/factors/gp_motion_model.h"

namespace riskplan {

// Residuals (one per body sphere k):  r_k = e_k(q(τ)) / σ_obs with e_k the hinge of
// sphereHinge (obstacle_factor.h) and q(τ) the configuration part of
//   x(τ) = Λ(τ) x_i + Ψ(τ) x_{i+1}      (gp_motion_model.h).
// Parameter blocks: x_i (2d), x_{i+1} (2d). Chain rule:
//   ∂r_k/∂x_i = ∂r_k/∂q · [λ_qq I, λ_qv I],  ∂r_k/∂x_{i+1} = ∂r_k/∂q · [ψ_qq I, ψ_qv I].
// τ ∈ [0, Δ] s from t_i; Δ the interval length. ε, σ_obs in m. The factor keeps references
// to sdf and robot: both must outlive it.
template <int D>
class InterpolatedObstacleFactor final : public ceres::CostFunction {
 public:
  // Throws std::invalid_argument as ObstacleFactor, and unless Δ > 0 and 0 ≤ τ ≤ Δ.
  InterpolatedObstacleFactor(const SignedDistanceField& sdf, const RobotModel& robot,
                             double epsilon_m, double sigma_obs, double dt_s, double tau_s);

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

  const GpInterpolationCoefficients& coefficients() const { return coefficients_; }

 private:
  const SignedDistanceField* sdf_;
  const RobotModel* robot_;
  double epsilon_m_;
  double inv_sigma_;
  GpInterpolationCoefficients coefficients_;
};

extern template class InterpolatedObstacleFactor<2>;
extern template class InterpolatedObstacleFactor<3>;

}  // namespace riskplan
