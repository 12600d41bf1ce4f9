#include "riskplan/factors/gp_prior_factor.h"

#include <algorithm>

namespace riskplan {

template <int D>
GpPriorFactor<D>::GpPriorFactor(double dt_s, const ConfigMatrix<D>& qc)
    : dt_s_(dt_s), whitening_(gpWhitening<D>(dt_s, qc)) {
  j_r_x_i_ = whitening_ * gpTransition<D>(dt_s);
  j_r_x_next_ = -whitening_;
}

template <int D>
bool GpPriorFactor<D>::Evaluate(double const* const* parameters, double* residuals,
                                double** jacobians) const {
  residual(whitening_, dt_s_, parameters[0], parameters[1], residuals);
  if (jacobians != nullptr) {
    constexpr int kSize = 2 * D * 2 * D;
    if (jacobians[0] != nullptr) std::copy_n(j_r_x_i_.data(), kSize, jacobians[0]);
    if (jacobians[1] != nullptr) std::copy_n(j_r_x_next_.data(), kSize, jacobians[1]);
  }
  return true;
}

template class GpPriorFactor<2>;
template class GpPriorFactor<3>;

}  // namespace riskplan
