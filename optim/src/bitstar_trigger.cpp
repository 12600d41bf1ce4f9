#include "riskplan/optim/bitstar_trigger.h"
#include "riskplan/core/format.h"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace riskplan {
namespace {

const ReplanTriggerParameters& validated(const ReplanTriggerParameters& p) {
  // RiskMetric checks each β ∈ (0, 1) itself; the ordering is the trigger's own condition.
  if (!(p.snapshot_beta < p.beta)) {
    throw std::invalid_argument("ReplanTrigger: snapshot_beta (" + formatNumber(p.snapshot_beta) +
                                ") must be smaller than beta (" + formatNumber(p.beta) + ")");
  }
  return p;
}

}  // namespace

ReplanTrigger::ReplanTrigger(std::shared_ptr<const GaussianProcess> gp,
                             ReplanTriggerParameters parameters)
    : gp_(std::move(gp)),
      parameters_(validated(parameters)),
      live_metric_(parameters.metric, parameters.beta),
      snapshot_metric_(parameters.metric, parameters.snapshot_beta) {
  if (!gp_) throw std::invalid_argument("ReplanTrigger: null GP");
}

void ReplanTrigger::snapshot(std::vector<Eigen::Vector2d> points) {
  points_ = std::move(points);
  bounds_.resize(points_.size());
  for (std::size_t i = 0; i < points_.size(); ++i) {
    const GpPrediction g = gp_->predict(points_[i], false);
    bounds_[i] = snapshot_metric_.value(g.mean, g.stddev);
  }
  snapshot_revision_ = gp_->revision();
}

std::optional<ReplanTriggerEvent> ReplanTrigger::check(std::size_t first_index) const {
  // Same GP: r_β − r_β′ = (c_β − c_β′)σ ≤ 0 with σ floored above zero, so no point can fire
  // (for the expectation both are μ and the strict '>' fails).
  if (gp_->revision() == snapshot_revision_) return std::nullopt;
  for (std::size_t i = first_index; i < points_.size(); ++i) {
    const GpPrediction g = gp_->predict(points_[i], false);
    const double risk = live_metric_.value(g.mean, g.stddev);
    if (risk > bounds_[i]) return ReplanTriggerEvent{i, points_[i], risk, bounds_[i]};
  }
  return std::nullopt;
}

}  // namespace riskplan
