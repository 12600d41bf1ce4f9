#include "riskplan/factors/velocity_limit_factor.h"
#include "riskplan/core/format.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace riskplan {

template <int D>
VelocityLimitFactor<D>::VelocityLimitFactor(double max_speed_mps, double sigma_mps)
    : max_speed_mps_(max_speed_mps) {
  if (!(max_speed_mps > 0.0) || !std::isfinite(max_speed_mps)) {
    throw std::invalid_argument("VelocityLimitFactor: max_speed_mps = " +
                                formatNumber(max_speed_mps) + " must be positive");
  }
  if (!(sigma_mps > 0.0) || !std::isfinite(sigma_mps)) {
    throw std::invalid_argument("VelocityLimitFactor: sigma_mps = " + formatNumber(sigma_mps) +
                                " must be positive");
  }
  inv_sigma_ = 1.0 / sigma_mps;
}

template <int D>
bool VelocityLimitFactor<D>::Evaluate(double const* const* parameters, double* residuals,
                                      double** jacobians) const {
  const double* x = parameters[0];
  residuals[0] = excessSpeed(x, max_speed_mps_, inv_sigma_);
  if (jacobians != nullptr && jacobians[0] != nullptr) {
    double* j = jacobians[0];
    std::fill_n(j, 2 * D, 0.0);
    if (residuals[0] > 0.0) {
      const double speed = std::hypot(x[D], x[D + 1]);
      j[D] = inv_sigma_ * x[D] / speed;
      j[D + 1] = inv_sigma_ * x[D + 1] / speed;
    }
  }
  return true;
}

template class VelocityLimitFactor<2>;
template class VelocityLimitFactor<3>;

}  // namespace riskplan
