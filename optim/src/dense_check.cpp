#include "riskplan/optim/dense_check.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

namespace riskplan {

DenseCheck denseCheck(const CollisionChecker& checker, const World& world, const RobotModel& robot,
                      const Trajectory& trajectory, double time_offset_s, const RiskCost* risk_cost,
                      double max_step_m) {
  DenseCheck report;
  if (trajectory.numIntervals() < 1) return report;
  if (!(max_step_m > 0.0)) max_step_m = 0.5 * world.occupancy.resolution();
  const int d = trajectory.configurationDim();

  // Interior points per interval so that every sphere centre moves at most max_step_m between
  // checks: bound each interval's sphere travel by |Δp| + max|offset|·|Δθ| over a fine probe
  // sampling, with a 10 % margin for the probe's chord shortfall.
  double max_offset = 0.0;
  for (const BodySphere& sphere : robot.spheres()) {
    max_offset = std::max(max_offset, sphere.offset.norm());
  }
  constexpr int kProbeSteps = 16;
  constexpr double kProbeMargin = 1.1;
  const Trajectory probe = densify(trajectory, kProbeSteps - 1);
  // A plan that leaves the world (or is not finite, e.g. a diverged solve) fails the check
  // outright: the dense check would count it as a collision anyway, and densifying a plan that
  // jumps by kilometres at max_step_m would exhaust memory.
  for (int k = 0; k < probe.numStates(); ++k) {
    const Eigen::Vector2d p = probe.q(k).head<2>();
    if (!p.allFinite() || !world.bounds.contains(p)) {
      report.evaluated = true;
      report.collision_free = false;
      report.inside_bounds = false;
      report.min_clearance_m = -kMaxReportedClearance;  // "no clearance at all"
      report.first_collision_time_s = time_offset_s + probe.time(k);
      report.num_dense_points = probe.numStates();
      return report;
    }
  }
  double max_interval_travel = 0.0;
  for (int i = 0; i < trajectory.numIntervals(); ++i) {
    double travel = 0.0;
    for (int j = 0; j < kProbeSteps; ++j) {
      const int k = i * kProbeSteps + j;
      travel += (probe.q(k + 1).head<2>() - probe.q(k).head<2>()).norm();
      if (d == 3) travel += max_offset * std::abs(probe.q(k + 1)[2] - probe.q(k)[2]);
    }
    max_interval_travel = std::max(max_interval_travel, travel);
  }
  const int points_per_interval =
      std::max(0, static_cast<int>(std::ceil(kProbeMargin * max_interval_travel / max_step_m)) - 1);
  const Trajectory dense = densify(trajectory, points_per_interval);

  const std::vector<Eigen::VectorXd> qs = configurations(dense);
  const CollisionReport collision = checker.check(robot, qs);
  report.evaluated = true;
  report.collision_free = collision.collision_free;
  report.inside_bounds = collision.inside_bounds;
  report.min_clearance_m = collision.min_clearance;
  report.first_collision_time_s = collision.first_collision_index < 0
                                      ? -1.0
                                      : time_offset_s + dense.time(collision.first_collision_index);
  report.path_length_m = polylineLength(dense);
  report.num_dense_points = dense.numStates();

  if (risk_cost != nullptr) {
    // max r_β over the dense points and the first point that attains it. r_β ≤ r̄ (the O(n)
    // bound, math.md#risk-skip), so visiting the points by decreasing r̄ the scan can stop at
    // the first r̄ below the best r_β so far: the same maximum, the same point, the same bits
    // as evaluating r_β everywhere, at a fraction of the triangular solves.
    report.risk_evaluated = true;
    report.max_risk = -std::numeric_limits<double>::infinity();
    std::vector<std::pair<double, int>> by_bound(static_cast<std::size_t>(dense.numStates()));
    for (int i = 0; i < dense.numStates(); ++i) {
      by_bound[static_cast<std::size_t>(i)] = {
          risk_cost->riskUpperBound(dense.q(i).head<2>()), i};
    }
    std::stable_sort(by_bound.begin(), by_bound.end(),
                     [](const auto& a, const auto& b) { return a.first > b.first; });
    int best_index = -1;
    for (const auto& [bound, i] : by_bound) {
      if (bound < report.max_risk) break;  // no later point can reach the maximum
      const Eigen::Vector2d p = dense.q(i).head<2>();
      const double r = risk_cost->risk(p);
      if (r > report.max_risk || (r == report.max_risk && i < best_index)) {
        report.max_risk = r;
        report.max_risk_point = p;
        best_index = i;
      }
    }
  }
  if (robot.type() == RobotType::kCar) {
    for (int i = 0; i < dense.numStates(); ++i) {
      const double* x = dense.state(i);
      const double speed = std::hypot(x[3], x[4]);
      if (speed < kSlipMinSpeedMps) continue;
      const double lateral = x[4] * std::cos(x[2]) - x[3] * std::sin(x[2]);
      const double longitudinal = x[3] * std::cos(x[2]) + x[4] * std::sin(x[2]);
      report.max_slip_angle_rad = std::max(report.max_slip_angle_rad,
                                           std::atan2(std::abs(lateral), std::abs(longitudinal)));
    }
  }
  return report;
}

DenseCheck evaluatePlan(const World& world, const RobotModel& robot, const Trajectory& trajectory,
                        const RiskCost* risk_cost, double max_step_m) {
  return denseCheck(CollisionChecker(world), world, robot, trajectory, 0.0, risk_cost, max_step_m);
}

}  // namespace riskplan
