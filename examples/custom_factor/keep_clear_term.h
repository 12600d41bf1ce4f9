#pragma once
// "Keep clear of this point": a user-defined cost term for riskplan's trajectory optimiser,
// written against the installed headers only (riskplan/optim/cost_term.h).

#include <ceres/cost_function.h>

#include <Eigen/Core>
#include <algorithm>
#include <atomic>
#include <memory>
#include <stdexcept>
#include <string>

#include "riskplan/optim/cost_term.h"

namespace custom_factor {

// Residual (1) on one configuration q (a single parameter block of d values, d = 2 or 3):
//   r = max(0, R − |p − c|)/σ,  p = q[0:2] the planar position,
// so the cost ½r² is zero outside the disc of radius R around c and grows quadratically
// inside it. Jacobian: ∂r/∂p = −(p − c)ᵀ/(|p − c| σ) inside the disc, 0 outside (and at c
// itself, where the direction is undefined); ∂r/∂θ = 0. c, R, σ in m.
// riskplan applies it at support states and at GP-interpolated points; the chain rule to the
// support states is riskplan's (InterpolatedCost), not ours.
class KeepClearHinge final : public ceres::CostFunction {
 public:
  KeepClearHinge(int configuration_dim, const Eigen::Vector2d& centre, double radius_m,
                 double sigma_m)
      : d_(configuration_dim), centre_(centre), radius_m_(radius_m), inv_sigma_(1.0 / sigma_m) {
    set_num_residuals(1);
    mutable_parameter_block_sizes()->assign(1, configuration_dim);
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const Eigen::Vector2d offset = Eigen::Vector2d(parameters[0][0], parameters[0][1]) - centre_;
    const double distance = offset.norm();
    const bool inside = distance < radius_m_;
    residuals[0] = inside ? (radius_m_ - distance) * inv_sigma_ : 0.0;
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      double* d_r_d_q = jacobians[0];
      std::fill_n(d_r_d_q, d_, 0.0);
      if (inside && distance > 0.0) {
        d_r_d_q[0] = -offset.x() / distance * inv_sigma_;
        d_r_d_q[1] = -offset.y() / distance * inv_sigma_;
      }
    }
    return true;
  }

 private:
  int d_;
  Eigen::Vector2d centre_;
  double radius_m_;
  double inv_sigma_;
};

// The term: KeepClearHinge at every free support state and at the obstacle checks'
// interpolated times of every interval of each window (PointwiseCostTerm), rebuilt at every
// replan. It counts the windows it was added to (atomically: terms may be shared by threads).
class KeepClearTerm final : public riskplan::PointwiseCostTerm {
 public:
  // Throws std::invalid_argument for R ≤ 0 or σ ≤ 0.
  KeepClearTerm(const Eigen::Vector2d& centre, double radius_m, double sigma_m)
      : centre_(centre), radius_m_(radius_m), sigma_m_(sigma_m) {
    if (!(radius_m > 0.0)) {
      throw std::invalid_argument("KeepClearTerm: radius_m = " + std::to_string(radius_m));
    }
    if (!(sigma_m > 0.0)) {
      throw std::invalid_argument("KeepClearTerm: sigma_m = " + std::to_string(sigma_m));
    }
  }

  void addResiduals(riskplan::CostTermContext& context) const override {
    ++windows_;
    PointwiseCostTerm::addResiduals(context);
  }

  // A fresh cost function per point and per window: the window's ceres::Problem owns it.
  std::unique_ptr<ceres::CostFunction> makeCost(const riskplan::CostPoint& point) const override {
    return std::make_unique<KeepClearHinge>(point.configuration_dim, centre_, radius_m_, sigma_m_);
  }

  int windows() const { return windows_.load(); }

 private:
  Eigen::Vector2d centre_;
  double radius_m_;
  double sigma_m_;
  mutable std::atomic<int> windows_{0};
};

}  // namespace custom_factor
