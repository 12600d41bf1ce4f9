#include "riskplan/factors/interpolated_cost.h"

#include <stdexcept>
#include <string>
#include <vector>

namespace riskplan {
namespace {

// Checks d and the inner cost's shape; returns the inner block's size.
int innerBlockSize(const std::unique_ptr<ceres::CostFunction>& inner, int d, const char* who,
                   bool allow_state) {
  if (d != 2 && d != 3) {
    throw std::invalid_argument(std::string(who) + ": configuration_dim = " + std::to_string(d) +
                                " must be 2 or 3");
  }
  if (inner == nullptr) throw std::invalid_argument(std::string(who) + ": inner cost is null");
  if (inner->num_residuals() < 1) {
    throw std::invalid_argument(std::string(who) + ": inner cost has " +
                                std::to_string(inner->num_residuals()) + " residuals");
  }
  const std::vector<int>& sizes = inner->parameter_block_sizes();
  const bool ok = sizes.size() == 1 && (sizes[0] == d || (allow_state && sizes[0] == 2 * d));
  if (!ok) {
    std::string shape;
    for (int s : sizes) shape += (shape.empty() ? "" : ", ") + std::to_string(s);
    throw std::invalid_argument(
        std::string(who) + ": inner cost has parameter blocks [" + shape +
        "], expected one block of " + std::to_string(d) +
        (allow_state ? " (q) or " + std::to_string(2 * d) + " (x)" : " (q)") + " values");
  }
  return sizes[0];
}

// Scratch for the inner Jacobian: on the stack for the usual small costs.
class Scratch {
 public:
  explicit Scratch(int size) {
    if (size > kSmall) large_.resize(static_cast<std::size_t>(size));
    data_ = size > kSmall ? large_.data() : small_;
  }
  double* data() { return data_; }

 private:
  static constexpr int kSmall = 64;
  double small_[kSmall];
  std::vector<double> large_;
  double* data_;
};

}  // namespace

InterpolatedCost::InterpolatedCost(std::unique_ptr<ceres::CostFunction> inner,
                                   int configuration_dim, double dt_s, double tau_s)
    : d_(configuration_dim), coefficients_(gpInterpolationCoefficients(tau_s, dt_s)) {
  inner_on_state_ = innerBlockSize(inner, d_, "InterpolatedCost", true) == 2 * d_;
  inner_ = std::move(inner);
  set_num_residuals(inner_->num_residuals());
  mutable_parameter_block_sizes()->assign(2, 2 * d_);
}

bool InterpolatedCost::Evaluate(double const* const* parameters, double* residuals,
                                double** jacobians) const {
  const GpInterpolationCoefficients& c = coefficients_;
  const int d = d_;
  double z[6];  // q(τ) or x(τ), at most 2d = 6 values
  if (inner_on_state_) {
    gpInterpolateState(c, d, parameters[0], parameters[1], z);
  } else {
    gpInterpolateConfiguration(c, d, parameters[0], parameters[1], z);
  }
  const double* inner_parameters[1] = {z};
  const bool want_jacobian =
      jacobians != nullptr && (jacobians[0] != nullptr || jacobians[1] != nullptr);
  if (!want_jacobian) return inner_->Evaluate(inner_parameters, residuals, nullptr);

  const int m = num_residuals();
  const int n = inner_on_state_ ? 2 * d : d;
  Scratch scratch(m * n);
  double* inner_jacobians[1] = {scratch.data()};
  if (!inner_->Evaluate(inner_parameters, residuals, inner_jacobians)) return false;
  for (int k = 0; k < m; ++k) {
    const double* d_r_d_z = scratch.data() + k * n;
    for (int j = 0; j < d; ++j) {
      const double d_r_d_q = d_r_d_z[j];
      const double d_r_d_v = inner_on_state_ ? d_r_d_z[d + j] : 0.0;
      if (jacobians[0] != nullptr) {
        double* row = jacobians[0] + k * 2 * d;
        row[j] = c.lambda_qq * d_r_d_q + c.lambda_vq * d_r_d_v;
        row[d + j] = c.lambda_qv * d_r_d_q + c.lambda_vv * d_r_d_v;
      }
      if (jacobians[1] != nullptr) {
        double* row = jacobians[1] + k * 2 * d;
        row[j] = c.psi_qq * d_r_d_q + c.psi_vq * d_r_d_v;
        row[d + j] = c.psi_qv * d_r_d_q + c.psi_vv * d_r_d_v;
      }
    }
  }
  return true;
}

ConfigurationCost::ConfigurationCost(std::unique_ptr<ceres::CostFunction> inner,
                                     int configuration_dim)
    : d_(configuration_dim) {
  innerBlockSize(inner, d_, "ConfigurationCost", false);
  inner_ = std::move(inner);
  set_num_residuals(inner_->num_residuals());
  mutable_parameter_block_sizes()->assign(1, 2 * d_);
}

bool ConfigurationCost::Evaluate(double const* const* parameters, double* residuals,
                                 double** jacobians) const {
  const int d = d_;
  const double* inner_parameters[1] = {parameters[0]};  // q is the head of x
  if (jacobians == nullptr || jacobians[0] == nullptr) {
    return inner_->Evaluate(inner_parameters, residuals, nullptr);
  }
  const int m = num_residuals();
  Scratch scratch(m * d);
  double* inner_jacobians[1] = {scratch.data()};
  if (!inner_->Evaluate(inner_parameters, residuals, inner_jacobians)) return false;
  for (int k = 0; k < m; ++k) {
    double* row = jacobians[0] + k * 2 * d;
    for (int j = 0; j < d; ++j) {
      row[j] = scratch.data()[k * d + j];
      row[d + j] = 0.0;
    }
  }
  return true;
}

}  // namespace riskplan
