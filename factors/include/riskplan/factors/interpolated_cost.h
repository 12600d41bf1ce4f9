#pragma once
// Adapters that lift a user's cost on one configuration or state to the trajectory's parameter
// blocks: at a GP-interpolated point between two support states
// (docs/math.md#gp-interpolation), or at one support state. The user writes the cost and its
// Jacobian once, on the point; the chain rule through Λ(τ), Ψ(τ) is done here (the plumbing of
// riskplan/optim/cost_term.h).

#include <ceres/cost_function.h>

#include <memory>

#include "riskplan/factors/gp_motion_model.h"

namespace riskplan {

// Residuals (m = inner.num_residuals()):  r = g(z(τ)), g the inner cost function and
//   z(τ) = q(τ)  if inner's one parameter block has d values (a cost on the configuration),
//   z(τ) = x(τ)  if it has 2d values (a cost on the state [q; q̇]),
//   x(τ) = Λ(τ) x_i + Ψ(τ) x_{i+1}      (gp_motion_model.h).
// Parameter blocks: x_i (2d), x_{i+1} (2d). Chain rule, with J = ∂g/∂z (m × |z|, row-major)
// split into J_q (its first d columns) and J_q̇ (the other d; zero when |z| = d):
//   ∂r/∂q_i     = λ_qq J_q + λ_vq J_q̇,   ∂r/∂q̇_i     = λ_qv J_q + λ_vv J_q̇,
//   ∂r/∂q_{i+1} = ψ_qq J_q + ψ_vq J_q̇,   ∂r/∂q̇_{i+1} = ψ_qv J_q + ψ_vv J_q̇.
// τ ∈ [0, Δ] s from t_i; Δ the interval length, s. Units of r are the inner cost's.
// Owns inner. Evaluate is const and allocates nothing shared, so it is as thread-safe as
// inner's Evaluate (Ceres evaluates residual blocks concurrently with num_threads > 1).
class InterpolatedCost final : public ceres::CostFunction {
 public:
  // Throws std::invalid_argument for a null inner, an inner with no residuals or other than one
  // parameter block of d or 2d values, d ∉ {2, 3}, or unless Δ > 0 and 0 ≤ τ ≤ Δ.
  InterpolatedCost(std::unique_ptr<ceres::CostFunction> inner, int configuration_dim, double dt_s,
                   double tau_s);

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

  const ceres::CostFunction& inner() const { return *inner_; }
  const GpInterpolationCoefficients& coefficients() const { return coefficients_; }

 private:
  std::unique_ptr<ceres::CostFunction> inner_;
  int d_;
  bool inner_on_state_;  // inner block is x (2d) rather than q (d)
  GpInterpolationCoefficients coefficients_;
};

// Residuals: r = g(q), g the inner cost on the configuration q (one block of d values), applied
// to a support state x = [q; q̇]. Parameter block: x (2d). Jacobian: ∂r/∂x = [∂g/∂q, 0].
// Owns inner; thread-safe as InterpolatedCost.
class ConfigurationCost final : public ceres::CostFunction {
 public:
  // Throws std::invalid_argument for a null inner, an inner with no residuals or other than one
  // parameter block of d values, or d ∉ {2, 3}.
  ConfigurationCost(std::unique_ptr<ceres::CostFunction> inner, int configuration_dim);

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

  const ceres::CostFunction& inner() const { return *inner_; }

 private:
  std::unique_ptr<ceres::CostFunction> inner_;
  int d_;
};

}  // namespace riskplan
