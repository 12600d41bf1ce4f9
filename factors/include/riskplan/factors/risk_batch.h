#pragma once
// All risk factors of one Ceres problem evaluated together (docs/math.md#risk-batch).
//
// Ceres calls PrepareForEvaluation before it evaluates the residual blocks at a point, with
// the parameter blocks already holding that point. The batch then computes the position of
// every registered risk point from the blocks, runs RiskCost::evaluateCostMany once (one
// multi-right-hand-side triangular solve for the points the skip rule cannot settle), and each
// risk factor reads its slot instead of solving alone. A factor whose position does not match
// its slot bit for bit (an evaluation outside a solve, or a point the callback did not
// prepare) evaluates by itself, so a stale slot can cost time but never give a wrong value.

#include <ceres/evaluation_callback.h>

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "riskplan/factors/gp_motion_model.h"
#include "riskplan/gp/risk_cost.h"

namespace riskplan {

class RiskBatch final : public ceres::EvaluationCallback {
 public:
  static constexpr int kMaxConfigurationDim = 8;

  // configuration_dim d: each state block is [q; q̇] of 2d doubles, p = q[0:2].
  // Throws std::invalid_argument for a null risk cost or d outside [2, kMaxConfigurationDim].
  RiskBatch(std::shared_ptr<const RiskCost> risk_cost, int configuration_dim);

  // Registers a point and returns its slot: p = x[0:2] of a support state, or p(τ) of the GP
  // interpolation between x_a and x_b with coefficients c (gp_motion_model.h). The pointers
  // are the problem's parameter blocks and must outlive the batch's use.
  int addSupportPoint(const double* x);
  int addInterpolatedPoint(const double* x_a, const double* x_b,
                           const GpInterpolationCoefficients& c);

  void PrepareForEvaluation(bool evaluate_jacobians, bool new_evaluation_point) override;

  // The slot's value if it was prepared at exactly p, with the gradient when with_gradient;
  // nullptr otherwise (the caller then evaluates p itself).
  const RiskCostValue* lookup(int slot, const Eigen::Vector2d& p, bool with_gradient) const;

  // Batched evaluations run so far (PrepareForEvaluation calls that computed anything).
  int numBatches() const { return num_batches_; }

 private:
  struct Point {
    const double* x_a;
    const double* x_b;  // null: a support point
    GpInterpolationCoefficients coefficients;
  };
  Eigen::Vector2d position(const Point& point) const;

  std::shared_ptr<const RiskCost> risk_cost_;
  int configuration_dim_;
  std::vector<Point> points_;
  std::vector<Eigen::Vector2d> positions_;  // where values_ were computed
  std::vector<RiskCostValue> values_;
  bool prepared_ = false;
  bool with_gradient_ = false;
  int num_batches_ = 0;
};

}  // namespace riskplan
