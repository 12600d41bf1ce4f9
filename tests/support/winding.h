#pragma once
// Independent homotopy check for planner tests: the angle a path sweeps about a point.

#include <Eigen/Core>
#include <cmath>
#include <vector>

namespace riskplan::testing {

// Angle swept about c along the polyline, rad (each step's angle wrapped to (−π, π]);
// counter-clockwise positive.
inline double sweptAngle(const std::vector<Eigen::Vector2d>& polyline, const Eigen::Vector2d& c) {
  double total = 0.0;
  for (std::size_t m = 1; m < polyline.size(); ++m) {
    const Eigen::Vector2d a = polyline[m - 1] - c;
    const Eigen::Vector2d b = polyline[m] - c;
    total += std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b));
  }
  return total;
}

}  // namespace riskplan::testing
