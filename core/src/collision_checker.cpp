// Dense collision check against the occupancy grid (not the SDF).
//
// Each occupied cell is the closed square [x0, x0 + res] × [y0, y0 + res]. A sphere of radius
// r at centre p has clearance c = dist(p, occupied squares) − r, and is free only when c > 0:
// touching counts as collision, since a planner that only just touches has no margin for
// tracking error. A configuration is free when every sphere is free and every sphere's disc
// lies inside the world bounds (closed: the disc may touch the boundary).
//
// Nearest occupied square: for a grid row j, the square-to-point distance is
// hypot(gap_x(i), gap_y(j)) and gap_x grows monotonically away from the column containing p,
// so the nearest occupied cell of that row is the first one found left or right of p's column:
// an O(1) lookup in the precomputed next-occupied-left/right tables. Rows are visited outwards
// from p's row and each direction stops as soon as the row's gap_y alone reaches the best
// distance found (or the search cap), so a query costs O(min(cap, best)/res) row lookups.

#include "riskplan/core/collision_checker.h"
#include "riskplan/core/format.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace riskplan {
namespace {

// Gap between coordinate a and the interval [lo, lo + len]; 0 inside it.
double intervalGap(double a, double lo, double len) {
  return std::max({lo - a, a - (lo + len), 0.0});
}

// floor(x) clamped to [lo, hi] before the conversion, so huge or infinite x cannot overflow.
int clampedFloor(double x, int lo, int hi) {
  return static_cast<int>(
      std::clamp(std::floor(x), static_cast<double>(lo), static_cast<double>(hi)));
}

}  // namespace

CollisionChecker::CollisionChecker(const World& world)
    : bounds_(world.bounds),
      origin_(world.occupancy.origin()),
      resolution_(world.occupancy.resolution()),
      width_(world.occupancy.width()),
      height_(world.occupancy.height()) {
  const std::size_t cells = static_cast<std::size_t>(width_) * height_;
  next_occupied_right_.resize(cells);
  next_occupied_left_.resize(cells);
  for (int iy = 0; iy < height_; ++iy) {
    const std::size_t row = static_cast<std::size_t>(iy) * width_;
    int next = width_;
    for (int ix = width_ - 1; ix >= 0; --ix) {
      if (world.occupancy.occupied(ix, iy)) next = ix;
      next_occupied_right_[row + ix] = next;
    }
    int prev = -1;
    for (int ix = 0; ix < width_; ++ix) {
      if (world.occupancy.occupied(ix, iy)) prev = ix;
      next_occupied_left_[row + ix] = prev;
    }
  }
}

double CollisionChecker::distanceToOccupied(const Eigen::Vector2d& p, double max_distance_m) const {
  double best = max_distance_m;
  if (width_ <= 0 || height_ <= 0) return best;
  const double u = (p.x() - origin_.x()) / resolution_;
  const double v = (p.y() - origin_.y()) / resolution_;
  const int column = clampedFloor(u, 0, width_ - 1);
  const int row = clampedFloor(v, -1, height_);  // −1 / height_: p lies below / above the grid

  auto visit_row = [&](int iy, double gap_y) {
    const std::size_t base = static_cast<std::size_t>(iy) * width_;
    const int right = next_occupied_right_[base + column];
    const int left = next_occupied_left_[base + column];
    for (const int ix : {right, left}) {
      if (ix < 0 || ix >= width_) continue;
      const double gap_x = intervalGap(p.x(), origin_.x() + ix * resolution_, resolution_);
      best = std::min(best, std::hypot(gap_x, gap_y));
    }
  };
  for (int iy = std::max(row, 0); iy < height_; ++iy) {
    const double gap_y = intervalGap(p.y(), origin_.y() + iy * resolution_, resolution_);
    if (gap_y >= best) break;
    visit_row(iy, gap_y);
  }
  for (int iy = std::min(row - 1, height_ - 1); iy >= 0; --iy) {
    const double gap_y = intervalGap(p.y(), origin_.y() + iy * resolution_, resolution_);
    if (gap_y >= best) break;
    visit_row(iy, gap_y);
  }
  return best;
}

CollisionReport CollisionChecker::check(const RobotModel& robot,
                                        const std::vector<Eigen::VectorXd>& configurations) const {
  CollisionReport report;
  report.min_clearance = kMaxReportedClearance;
  const int dim = robot.configurationDim();
  const int num_spheres = static_cast<int>(robot.spheres().size());
  for (std::size_t i = 0; i < configurations.size(); ++i) {
    const Eigen::VectorXd& q = configurations[i];
    if (q.size() != dim) {
      throw std::invalid_argument("checkCollisions: configuration " + std::to_string(i) +
                                  " has length " + std::to_string(q.size()) + ", expected " +
                                  std::to_string(dim));
    }
    if (!q.allFinite()) {
      throw std::invalid_argument("checkCollisions: configuration " + std::to_string(i) +
                                  " is not finite");
    }
    for (int k = 0; k < num_spheres; ++k) {
      const Eigen::Vector2d centre = robot.sphereCentre(q.data(), k);
      const double radius = robot.spheres()[k].radius;
      const bool inside = (centre.array() - radius >= bounds_.min.array()).all() &&
                          (centre.array() + radius <= bounds_.max.array()).all();
      // Only the minimum clearance is reported, so the search never needs to look farther than
      // radius + (the minimum so far): a farther obstacle cannot lower it, and before any
      // collision the cap is ≥ radius, so every collision is still found. The result is exact
      // and equal to searching up to kMaxReportedClearance, but open space costs a small window
      // instead of a 5 m one (the replanner's dense check spent most of its time there).
      const double search = std::max(radius + report.min_clearance, 1e-9);
      const double clearance = distanceToOccupied(centre, search) - radius;
      report.min_clearance = std::min(report.min_clearance, clearance);
      if (!inside) report.inside_bounds = false;
      if ((!inside || clearance <= 0.0) && report.first_collision_index < 0) {
        report.first_collision_index = static_cast<int>(i);
        report.first_collision_point = centre;
      }
    }
  }
  report.collision_free = report.first_collision_index < 0;
  return report;
}

CollisionReport checkCollisions(const World& world, const RobotModel& robot,
                                const std::vector<Eigen::VectorXd>& configurations) {
  return CollisionChecker(world).check(robot, configurations);
}

// Each segment a→b is split into n = ⌈|b_xy − a_xy| / max_step⌉ equal pieces (at least one),
// all components (yaw included) interpolated linearly; every input vertex is kept.
std::vector<Eigen::VectorXd> densifyPolyline(const std::vector<Eigen::VectorXd>& configurations,
                                             double max_step_m) {
  if (!(max_step_m > 0.0) || !std::isfinite(max_step_m)) {
    throw std::invalid_argument("densifyPolyline: max_step_m must be positive and finite, got " +
                                formatNumber(max_step_m));
  }
  constexpr double kMaxOutputSize = 1e7;  // guards against a tiny step exhausting memory
  std::vector<Eigen::VectorXd> out;
  if (configurations.empty()) return out;
  const Eigen::Index dim = configurations.front().size();
  if (dim < 2) {
    throw std::invalid_argument("densifyPolyline: configurations need at least x and y");
  }
  double total_pieces = 1.0;
  std::vector<int> pieces(configurations.size(), 0);
  for (std::size_t i = 0; i < configurations.size(); ++i) {
    if (configurations[i].size() != dim) {
      throw std::invalid_argument("densifyPolyline: configuration " + std::to_string(i) +
                                  " has length " + std::to_string(configurations[i].size()) +
                                  ", expected " + std::to_string(dim));
    }
    if (!configurations[i].allFinite()) {
      throw std::invalid_argument("densifyPolyline: configuration " + std::to_string(i) +
                                  " is not finite");
    }
    if (i == 0) continue;
    const double length = (configurations[i].head<2>() - configurations[i - 1].head<2>()).norm();
    const double n = std::max(1.0, std::ceil(length / max_step_m));
    total_pieces += n;
    if (total_pieces > kMaxOutputSize) {
      throw std::invalid_argument("densifyPolyline: max_step_m " + formatNumber(max_step_m) +
                                  " would produce more than 1e7 configurations");
    }
    pieces[i] = static_cast<int>(n);
  }
  out.reserve(static_cast<std::size_t>(total_pieces));
  out.push_back(configurations.front());
  for (std::size_t i = 1; i < configurations.size(); ++i) {
    const Eigen::VectorXd& a = configurations[i - 1];
    const Eigen::VectorXd& b = configurations[i];
    for (int s = 1; s < pieces[i]; ++s) {
      const double t = static_cast<double>(s) / pieces[i];
      out.push_back(a + t * (b - a));
    }
    out.push_back(b);
  }
  return out;
}

}  // namespace riskplan
