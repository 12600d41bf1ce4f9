#pragma once
// Obstacle hinge cost on the signed distance field at one support state
// (docs/math.md#obstacle-hinge).

#include <ceres/cost_function.h>

#include "riskplan/core/robot_model.h"
#include "riskplan/core/signed_distance_field.h"

namespace riskplan {

// Unweighted hinge of body sphere k at configuration q (length robot.configurationDim()):
//   e_k = max(0, ε + ρ_k − d(c_k(q))),  m,
// with c_k the sphere centre and d the SDF. If d_hinge_d_q is non-null it receives the
// d-vector ∂e_k/∂q = −∇d(c_k)ᵀ ∂c_k/∂q where the hinge is active, zero otherwise (at the
// kink e_k = 0 the one-sided zero derivative is used).
double sphereHinge(const SignedDistanceField& sdf, const RobotModel& robot, int k, double epsilon_m,
                   const double* q, double* d_hinge_d_q);

// Residuals (one per body sphere k):  r_k = e_k / σ_obs,  e_k as in sphereHinge, so the
// cost is ½ Σ_k e_k²/σ_obs². Parameter block: x (2d) = [q; q̇]; only q enters, the velocity
// columns of the Jacobian are zero. ε (m) is the safety margin, σ_obs (m) the weight.
// The factor keeps references to sdf and robot: both must outlive it.
template <int D>
class ObstacleFactor final : public ceres::CostFunction {
 public:
  // Throws std::invalid_argument if robot.configurationDim() ≠ D, ε < 0 or σ_obs ≤ 0.
  ObstacleFactor(const SignedDistanceField& sdf, const RobotModel& robot, double epsilon_m,
                 double sigma_obs);

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  const SignedDistanceField* sdf_;
  const RobotModel* robot_;
  double epsilon_m_;
  double inv_sigma_;
};

// Shared constructor checks of the obstacle factors.
void validateObstacleFactorArguments(const RobotModel& robot, int configuration_dim,
                                     double epsilon_m, double sigma_obs);

extern template class ObstacleFactor<2>;
extern template class ObstacleFactor<3>;

}  // namespace riskplan
