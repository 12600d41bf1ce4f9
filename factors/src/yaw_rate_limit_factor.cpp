#include "riskplan/factors/yaw_rate_limit_factor.h"

#include <algorithm>
#include <stdexcept>

#include "riskplan/core/format.h"

namespace riskplan {

YawRateLimitFactor::YawRateLimitFactor(double max_turn_rate_radps, double sigma_radps)
    : max_turn_rate_radps_(max_turn_rate_radps) {
  if (!(max_turn_rate_radps > 0.0) || !std::isfinite(max_turn_rate_radps)) {
    throw std::invalid_argument("YawRateLimitFactor: max_turn_rate_radps = " +
                                formatNumber(max_turn_rate_radps) + " must be positive");
  }
  if (!(sigma_radps > 0.0) || !std::isfinite(sigma_radps)) {
    throw std::invalid_argument("YawRateLimitFactor: sigma_radps = " + formatNumber(sigma_radps) +
                                " must be positive");
  }
  inv_sigma_ = 1.0 / sigma_radps;
}

bool YawRateLimitFactor::Evaluate(double const* const* parameters, double* residuals,
                                  double** jacobians) const {
  const double* x = parameters[0];
  residuals[0] = excessTurnRate(x, max_turn_rate_radps_, inv_sigma_);
  if (jacobians != nullptr && jacobians[0] != nullptr) {
    double* j = jacobians[0];
    std::fill_n(j, 6, 0.0);
    if (residuals[0] > 0.0) j[5] = x[5] < 0.0 ? -inv_sigma_ : inv_sigma_;
  }
  return true;
}

}  // namespace riskplan
