#include "riskplan/factors/state_prior_factor.h"
#include "riskplan/core/format.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace riskplan {

template <int D>
StatePriorFactor<D>::StatePriorFactor(const StateVector<D>& mean, double sigma)
    : StatePriorFactor(mean, StateVector<D>::Constant(sigma)) {}

template <int D>
StatePriorFactor<D>::StatePriorFactor(const StateVector<D>& mean, const StateVector<D>& sigmas)
    : mean_(mean) {
  if (!mean.allFinite()) throw std::invalid_argument("StatePriorFactor: mean must be finite");
  for (int j = 0; j < 2 * D; ++j) {
    if (!(sigmas[j] > 0.0) || !std::isfinite(sigmas[j])) {
      throw std::invalid_argument("StatePriorFactor: sigma[" + std::to_string(j) +
                                  "] = " + formatNumber(sigmas[j]) + " must be positive");
    }
  }
  inv_sigma_ = sigmas.cwiseInverse();
}

template <int D>
bool StatePriorFactor<D>::Evaluate(double const* const* parameters, double* residuals,
                                   double** jacobians) const {
  const double* x = parameters[0];
  for (int j = 0; j < 2 * D; ++j) residuals[j] = (x[j] - mean_[j]) * inv_sigma_[j];
  if (jacobians != nullptr && jacobians[0] != nullptr) {
    Eigen::Map<Eigen::Matrix<double, 2 * D, 2 * D, Eigen::RowMajor>> j_r_x(jacobians[0]);
    j_r_x.setZero();
    j_r_x.diagonal() = inv_sigma_;
  }
  return true;
}

template class StatePriorFactor<2>;
template class StatePriorFactor<3>;

}  // namespace riskplan
