#pragma once
// Event trigger of the sampling-based planner (docs/math.md#event-trigger, the paper's
// "event-triggered replanning"): replan when, at some state x̄ of the remaining plan,
//
//     r_β(ĝ*(x̄)) > r_β′(ĝ_n(x̄)),   β′ < β,
//
// ĝ_n the GP the plan was made with, ĝ* the current one. Every metric here is r = μ + c·σ with
// c_β′ > c_β, so r_β′(ĝ_n) is a more conservative bound than the plan was optimised for; the
// trigger fires only when the new belief exceeds even that bound, not on every small change.
// Independent of OMPL, so it can be tested (and reused) without a planner.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "riskplan/gp/gaussian_process.h"
#include "riskplan/gp/risk_metric.h"

namespace riskplan {

struct ReplanTriggerParameters {
  RiskMetricKind metric = RiskMetricKind::kConditionalValueAtRisk;
  double beta = 0.05;           // β of the live check r_β(ĝ*); the planner's β
  double snapshot_beta = 0.01;  // β′ < β of the stored bound r_β′(ĝ_n)
};

struct ReplanTriggerEvent {
  std::size_t index = 0;                            // into the snapshot's points
  Eigen::Vector2d point = Eigen::Vector2d::Zero();  // x̄
  double risk = 0.0;                                // r_β(ĝ*(x̄)), hazard units
  double bound = 0.0;  // r_β′(ĝ_n(x̄)) stored at the snapshot, hazard units
};

class ReplanTrigger {
 public:
  // gp is read live (it is ĝ* at every check). Throws std::invalid_argument for a null GP,
  // β or β′ outside (0, 1), or β′ ≥ β.
  ReplanTrigger(std::shared_ptr<const GaussianProcess> gp, ReplanTriggerParameters parameters);

  // Stores r_β′(ĝ_n(x_i)) for the plan's points under the GP as it is now (ĝ_n).
  void snapshot(std::vector<Eigen::Vector2d> points);

  // The first i ≥ first_index with r_β(ĝ*(x_i)) > bound_i, or nothing. While the GP has not
  // changed since the snapshot it cannot fire (c_β < c_β′, σ > 0) and returns at once.
  std::optional<ReplanTriggerEvent> check(std::size_t first_index = 0) const;

  const std::vector<Eigen::Vector2d>& points() const { return points_; }
  const std::vector<double>& bounds() const { return bounds_; }
  std::uint64_t snapshotRevision() const { return snapshot_revision_; }
  const ReplanTriggerParameters& parameters() const { return parameters_; }

 private:
  std::shared_ptr<const GaussianProcess> gp_;
  ReplanTriggerParameters parameters_;
  RiskMetric live_metric_;      // r_β
  RiskMetric snapshot_metric_;  // r_β′
  std::vector<Eigen::Vector2d> points_;
  std::vector<double> bounds_;
  std::uint64_t snapshot_revision_ = 0;
};

}  // namespace riskplan
