#include "riskplan/factors/nonholonomic_factor.h"
#include "riskplan/core/format.h"

#include <stdexcept>
#include <string>

namespace riskplan {

NonholonomicFactor::NonholonomicFactor(double sigma_nh) {
  if (!(sigma_nh > 0.0) || !std::isfinite(sigma_nh)) {
    throw std::invalid_argument("NonholonomicFactor: sigma_nh = " + formatNumber(sigma_nh) +
                                " must be positive");
  }
  inv_sigma_ = 1.0 / sigma_nh;
}

bool NonholonomicFactor::Evaluate(double const* const* parameters, double* residuals,
                                  double** jacobians) const {
  const double* x = parameters[0];
  residuals[0] = inv_sigma_ * lateralVelocity(x);
  if (jacobians != nullptr && jacobians[0] != nullptr) {
    const double c = std::cos(x[2]);
    const double s = std::sin(x[2]);
    double* j = jacobians[0];
    j[0] = 0.0;
    j[1] = 0.0;
    j[2] = -inv_sigma_ * (x[4] * s + x[3] * c);
    j[3] = -inv_sigma_ * s;
    j[4] = inv_sigma_ * c;
    j[5] = 0.0;
  }
  return true;
}

}  // namespace riskplan
