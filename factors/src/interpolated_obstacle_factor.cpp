#include "riskplan/factors/interpolated_obstacle_factor.h"

#include "riskplan/factors/obstacle_factor.h"

namespace riskplan {

template <int D>
InterpolatedObstacleFactor<D>::InterpolatedObstacleFactor(const SignedDistanceField& sdf,
                                                          const RobotModel& robot, double epsilon_m,
                                                          double sigma_obs, double dt_s,
                                                          double tau_s)
    : sdf_(&sdf),
      robot_(&robot),
      epsilon_m_(epsilon_m),
      inv_sigma_(1.0 / sigma_obs),
      coefficients_(gpInterpolationCoefficients(tau_s, dt_s)) {
  validateObstacleFactorArguments(robot, D, epsilon_m, sigma_obs);
  set_num_residuals(static_cast<int>(robot.spheres().size()));
  mutable_parameter_block_sizes()->assign(2, 2 * D);
}

template <int D>
bool InterpolatedObstacleFactor<D>::Evaluate(double const* const* parameters, double* residuals,
                                             double** jacobians) const {
  const GpInterpolationCoefficients& c = coefficients_;
  double q_tau[D];
  gpInterpolateConfiguration(c, D, parameters[0], parameters[1], q_tau);
  const bool want_jacobian =
      jacobians != nullptr && (jacobians[0] != nullptr || jacobians[1] != nullptr);
  double d_residual_d_q[D];
  const int num_spheres = num_residuals();
  for (int k = 0; k < num_spheres; ++k) {
    residuals[k] = inv_sigma_ * sphereHinge(*sdf_, *robot_, k, epsilon_m_, q_tau,
                                            want_jacobian ? d_residual_d_q : nullptr);
    if (!want_jacobian) continue;
    for (int j = 0; j < D; ++j) d_residual_d_q[j] *= inv_sigma_;
    gpChainConfigurationJacobian(c, D, d_residual_d_q,
                                 jacobians[0] != nullptr ? jacobians[0] + k * 2 * D : nullptr,
                                 jacobians[1] != nullptr ? jacobians[1] + k * 2 * D : nullptr);
  }
  return true;
}

template class InterpolatedObstacleFactor<2>;
template class InterpolatedObstacleFactor<3>;

}  // namespace riskplan
