#include "riskplan/optim/online_planner.h"

#include <algorithm>
#include <stdexcept>

namespace riskplan {

ReferenceSample sampleReference(const std::vector<ReferenceSample>& reference, double t) {
  if (reference.empty()) throw std::invalid_argument("sampleReference: empty reference");
  if (t <= reference.front().t) return reference.front();
  if (t >= reference.back().t) return reference.back();
  const auto upper = std::upper_bound(reference.begin(), reference.end(), t,
                                      [](double value, const ReferenceSample& s) { return value < s.t; });
  const ReferenceSample& b = *upper;
  const ReferenceSample& a = *(upper - 1);
  const double span = b.t - a.t;
  const double s = span > 0.0 ? (t - a.t) / span : 0.0;
  return {t, (1.0 - s) * a.q + s * b.q, (1.0 - s) * a.q_dot + s * b.q_dot};
}

PlanUpdate OnlinePlanner::followRoute(const RobotState& /*state*/,
                                      const std::vector<Eigen::Vector2d>& /*route*/,
                                      bool /*ends_at_goal*/, double /*speed_mps*/,
                                      const PlanAcceptor& /*accept*/) {
  PlanUpdate update;
  update.plan_usable = false;
  update.note = name() + " cannot follow a route";
  return update;
}

}  // namespace riskplan
