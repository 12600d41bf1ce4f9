#include "riskplan/factors/obstacle_factor.h"
#include "riskplan/core/format.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace riskplan {

double sphereHinge(const SignedDistanceField& sdf, const RobotModel& robot, int k, double epsilon_m,
                   const double* q, double* d_hinge_d_q) {
  const int d = robot.configurationDim();
  double d_centre_d_q[2 * 3];  // 2×d row-major, d ≤ 3
  Eigen::Vector2d d_sdf_d_point;
  const Eigen::Vector2d centre =
      robot.sphereCentre(q, k, d_hinge_d_q != nullptr ? d_centre_d_q : nullptr);
  const double distance = sdf.distance(centre, d_hinge_d_q != nullptr ? &d_sdf_d_point : nullptr);
  const double hinge = epsilon_m + robot.spheres()[k].radius - distance;
  if (hinge <= 0.0) {
    if (d_hinge_d_q != nullptr) std::fill_n(d_hinge_d_q, d, 0.0);
    return 0.0;
  }
  if (d_hinge_d_q != nullptr) {
    for (int j = 0; j < d; ++j) {
      d_hinge_d_q[j] =
          -(d_sdf_d_point.x() * d_centre_d_q[j] + d_sdf_d_point.y() * d_centre_d_q[d + j]);
    }
  }
  return hinge;
}

void validateObstacleFactorArguments(const RobotModel& robot, int configuration_dim,
                                     double epsilon_m, double sigma_obs) {
  if (robot.configurationDim() != configuration_dim) {
    throw std::invalid_argument("obstacle factor for d = " + std::to_string(configuration_dim) +
                                " given a robot with configuration dimension " +
                                std::to_string(robot.configurationDim()));
  }
  if (!(epsilon_m >= 0.0) || !std::isfinite(epsilon_m)) {
    throw std::invalid_argument("obstacle epsilon_m = " + formatNumber(epsilon_m) +
                                " must be finite and non-negative");
  }
  if (!(sigma_obs > 0.0) || !std::isfinite(sigma_obs)) {
    throw std::invalid_argument("obstacle sigma_obs = " + formatNumber(sigma_obs) +
                                " must be positive");
  }
}

template <int D>
ObstacleFactor<D>::ObstacleFactor(const SignedDistanceField& sdf, const RobotModel& robot,
                                  double epsilon_m, double sigma_obs)
    : sdf_(&sdf), robot_(&robot), epsilon_m_(epsilon_m), inv_sigma_(1.0 / sigma_obs) {
  validateObstacleFactorArguments(robot, D, epsilon_m, sigma_obs);
  set_num_residuals(static_cast<int>(robot.spheres().size()));
  mutable_parameter_block_sizes()->assign(1, 2 * D);
}

template <int D>
bool ObstacleFactor<D>::Evaluate(double const* const* parameters, double* residuals,
                                 double** jacobians) const {
  const double* q = parameters[0];
  double* jacobian = jacobians != nullptr ? jacobians[0] : nullptr;
  const int num_spheres = num_residuals();
  for (int k = 0; k < num_spheres; ++k) {
    double* row = jacobian != nullptr ? jacobian + k * 2 * D : nullptr;
    residuals[k] = inv_sigma_ * sphereHinge(*sdf_, *robot_, k, epsilon_m_, q, row);
    if (row != nullptr) {
      for (int j = 0; j < D; ++j) row[j] *= inv_sigma_;
      std::fill_n(row + D, D, 0.0);
    }
  }
  return true;
}

template class ObstacleFactor<2>;
template class ObstacleFactor<3>;

}  // namespace riskplan
