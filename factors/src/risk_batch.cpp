#include "riskplan/factors/risk_batch.h"

#include <stdexcept>
#include <string>
#include <utility>

namespace riskplan {

RiskBatch::RiskBatch(std::shared_ptr<const RiskCost> risk_cost, int configuration_dim)
    : risk_cost_(std::move(risk_cost)), configuration_dim_(configuration_dim) {
  if (risk_cost_ == nullptr) throw std::invalid_argument("RiskBatch: risk_cost is null");
  if (configuration_dim_ < 2 || configuration_dim_ > kMaxConfigurationDim) {
    throw std::invalid_argument(
        "RiskBatch: configuration_dim = " + std::to_string(configuration_dim_) + " outside [2, " +
        std::to_string(kMaxConfigurationDim) + "]");
  }
}

int RiskBatch::addSupportPoint(const double* x) {
  points_.push_back(Point{x, nullptr, {}});
  prepared_ = false;
  return static_cast<int>(points_.size()) - 1;
}

int RiskBatch::addInterpolatedPoint(const double* x_a, const double* x_b,
                                    const GpInterpolationCoefficients& c) {
  points_.push_back(Point{x_a, x_b, c});
  prepared_ = false;
  return static_cast<int>(points_.size()) - 1;
}

Eigen::Vector2d RiskBatch::position(const Point& point) const {
  if (point.x_b == nullptr) return Eigen::Vector2d(point.x_a[0], point.x_a[1]);
  // The factor's own interpolation, so a prepared slot matches it bit for bit.
  double q_tau[kMaxConfigurationDim];
  gpInterpolateConfiguration(point.coefficients, configuration_dim_, point.x_a, point.x_b, q_tau);
  return Eigen::Vector2d(q_tau[0], q_tau[1]);
}

void RiskBatch::PrepareForEvaluation(bool evaluate_jacobians, bool new_evaluation_point) {
  // The same point again: the values stand unless gradients are now wanted and were not made.
  if (!new_evaluation_point && prepared_ && (with_gradient_ || !evaluate_jacobians)) return;
  positions_.resize(points_.size());
  for (std::size_t k = 0; k < points_.size(); ++k) positions_[k] = position(points_[k]);
  values_ = risk_cost_->evaluateCostMany(positions_, evaluate_jacobians);
  with_gradient_ = evaluate_jacobians;
  prepared_ = true;
  ++num_batches_;
}

const RiskCostValue* RiskBatch::lookup(int slot, const Eigen::Vector2d& p,
                                       bool with_gradient) const {
  if (!prepared_ || (with_gradient && !with_gradient_) || slot < 0 ||
      static_cast<std::size_t>(slot) >= values_.size()) {
    return nullptr;
  }
  const Eigen::Vector2d& prepared_at = positions_[static_cast<std::size_t>(slot)];
  if (prepared_at.x() != p.x() || prepared_at.y() != p.y()) return nullptr;
  return &values_[static_cast<std::size_t>(slot)];
}

}  // namespace riskplan
