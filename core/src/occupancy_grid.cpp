#include "riskplan/core/occupancy_grid.h"
#include "riskplan/core/format.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace riskplan {

OccupancyGrid::OccupancyGrid(Eigen::Vector2d origin, double resolution, int width, int height)
    : origin_(std::move(origin)), resolution_(resolution), width_(width), height_(height) {
  if (!origin_.allFinite()) {
    throw std::invalid_argument("OccupancyGrid: origin must be finite");
  }
  if (!(resolution > 0.0) || !std::isfinite(resolution)) {
    throw std::invalid_argument("OccupancyGrid: resolution must be positive and finite, got " +
                                formatNumber(resolution));
  }
  if (width <= 0 || height <= 0) {
    throw std::invalid_argument("OccupancyGrid: width and height must be positive, got " +
                                std::to_string(width) + " x " + std::to_string(height));
  }
  cells_.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), 0);
}

Eigen::Vector2d OccupancyGrid::cellCentre(int ix, int iy) const {
  return origin_ + resolution_ * Eigen::Vector2d(ix + 0.5, iy + 0.5);
}

namespace {

// Closed sets throughout: a point on a primitive's boundary is inside it (conservative).

bool circleContains(const CircleObstacle& c, const Eigen::Vector2d& p) {
  return (p - c.centre).squaredNorm() <= c.radius * c.radius;
}

// p in the rectangle's body frame: R(−yaw)(p − centre); inside when |local| ≤ size/2 per axis.
bool rectangleContains(const RectangleObstacle& r, const Eigen::Vector2d& p) {
  const Eigen::Vector2d local = Eigen::Rotation2Dd(-r.yaw_rad) * (p - r.centre);
  return std::abs(local.x()) <= 0.5 * r.size.x() && std::abs(local.y()) <= 0.5 * r.size.y();
}

// Even-odd (crossing-number) rule, with points exactly on an edge counted as inside. For the
// simple polygons the interface promises this agrees with the non-zero winding rule; for a
// self-intersecting one, the even-odd rule leaves doubly covered regions outside.
bool polygonContains(const PolygonObstacle& poly, const Eigen::Vector2d& p) {
  const auto& v = poly.vertices;
  const std::size_t n = v.size();
  if (n < 3) return false;
  bool inside = false;
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Eigen::Vector2d& a = v[j];
    const Eigen::Vector2d& b = v[i];
    // On-edge test: collinear (exact zero cross product) and within the segment's box.
    const double cross = (b.x() - a.x()) * (p.y() - a.y()) - (b.y() - a.y()) * (p.x() - a.x());
    if (cross == 0.0 && p.x() >= std::min(a.x(), b.x()) && p.x() <= std::max(a.x(), b.x()) &&
        p.y() >= std::min(a.y(), b.y()) && p.y() <= std::max(a.y(), b.y())) {
      return true;
    }
    // Half-open rule on y, so a ray through a vertex is counted once.
    if ((a.y() > p.y()) != (b.y() > p.y())) {
      const double x_cross = a.x() + (p.y() - a.y()) * (b.x() - a.x()) / (b.y() - a.y());
      if (p.x() < x_cross) inside = !inside;
    }
  }
  return inside;
}

void validate(const ObstacleSet& obstacles) {
  for (std::size_t i = 0; i < obstacles.circles.size(); ++i) {
    const auto& c = obstacles.circles[i];
    if (!c.centre.allFinite() || !(c.radius >= 0.0) || !std::isfinite(c.radius)) {
      throw std::invalid_argument("rasterize: circle " + std::to_string(i) +
                                  " needs a finite centre and radius >= 0, got radius " +
                                  formatNumber(c.radius));
    }
  }
  for (std::size_t i = 0; i < obstacles.rectangles.size(); ++i) {
    const auto& r = obstacles.rectangles[i];
    if (!r.centre.allFinite() || !std::isfinite(r.yaw_rad) || !r.size.allFinite() ||
        (r.size.array() < 0.0).any()) {
      throw std::invalid_argument("rasterize: rectangle " + std::to_string(i) +
                                  " needs finite centre, yaw and sizes >= 0");
    }
  }
  for (std::size_t i = 0; i < obstacles.polygons.size(); ++i) {
    const auto& poly = obstacles.polygons[i];
    if (poly.vertices.size() < 3) {
      throw std::invalid_argument("rasterize: polygon " + std::to_string(i) + " has " +
                                  std::to_string(poly.vertices.size()) +
                                  " vertices, needs at least 3");
    }
    for (const auto& v : poly.vertices) {
      if (!v.allFinite()) {
        throw std::invalid_argument("rasterize: polygon " + std::to_string(i) +
                                    " has a non-finite vertex");
      }
    }
  }
}

// Marks the cells whose centre lies in [lo, hi] (the primitive's bounding box) and inside the
// primitive. The index range is widened by one cell and every candidate is tested exactly, so
// rounding in the range computation cannot drop a cell.
template <typename Contains>
void markBox(OccupancyGrid* grid, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi,
             Contains contains) {
  const double res = grid->resolution();
  const Eigen::Vector2d o = grid->origin();
  auto index_range = [res](double a, double b, double origin, int n, int* first, int* last) {
    const double fa = std::floor((a - origin) / res - 0.5) - 1.0;
    const double fb = std::ceil((b - origin) / res - 0.5) + 1.0;
    *first = static_cast<int>(std::clamp(fa, 0.0, static_cast<double>(n)));
    *last = static_cast<int>(std::clamp(fb, -1.0, static_cast<double>(n - 1)));
  };
  int x0, x1, y0, y1;
  index_range(lo.x(), hi.x(), o.x(), grid->width(), &x0, &x1);
  index_range(lo.y(), hi.y(), o.y(), grid->height(), &y0, &y1);
  for (int iy = y0; iy <= y1; ++iy) {
    for (int ix = x0; ix <= x1; ++ix) {
      if (contains(grid->cellCentre(ix, iy))) grid->setOccupied(ix, iy, true);
    }
  }
}

}  // namespace

bool ObstacleSet::contains(const Eigen::Vector2d& p) const {
  for (const auto& c : circles) {
    if (circleContains(c, p)) return true;
  }
  for (const auto& r : rectangles) {
    if (rectangleContains(r, p)) return true;
  }
  for (const auto& poly : polygons) {
    if (polygonContains(poly, p)) return true;
  }
  return false;
}

OccupancyGrid rasterize(const ObstacleSet& obstacles, const Eigen::Vector2d& origin,
                        double resolution, int width, int height) {
  validate(obstacles);
  OccupancyGrid grid(origin, resolution, width, height);
  for (const auto& c : obstacles.circles) {
    const Eigen::Vector2d r = Eigen::Vector2d::Constant(c.radius);
    markBox(&grid, c.centre - r, c.centre + r,
            [&c](const Eigen::Vector2d& p) { return circleContains(c, p); });
  }
  for (const auto& rect : obstacles.rectangles) {
    // Axis-aligned box of the rotated rectangle: half extents |R|·(size/2).
    const Eigen::Matrix2d abs_rot = Eigen::Rotation2Dd(rect.yaw_rad).toRotationMatrix().cwiseAbs();
    const Eigen::Vector2d half = abs_rot * (0.5 * rect.size);
    markBox(&grid, rect.centre - half, rect.centre + half,
            [&rect](const Eigen::Vector2d& p) { return rectangleContains(rect, p); });
  }
  for (const auto& poly : obstacles.polygons) {
    Eigen::Vector2d lo = poly.vertices.front();
    Eigen::Vector2d hi = lo;
    for (const auto& v : poly.vertices) {
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
    markBox(&grid, lo, hi, [&poly](const Eigen::Vector2d& p) { return polygonContains(poly, p); });
  }
  return grid;
}

}  // namespace riskplan
