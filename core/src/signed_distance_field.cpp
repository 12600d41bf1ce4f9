// Signed distance field from an occupancy grid.
//
// Construction (fromOccupancy): two exact Euclidean distance transforms between cell centres
// (Felzenszwalb & Huttenlocher 2012, the 1-D lower-envelope-of-parabolas transform run along
// rows, then along columns; O(cells) each):
//   D_occ(c)  = distance from centre c to the nearest occupied centre,
//   D_free(c) = distance from centre c to the nearest free centre.
// Sign and offset put the zero level on the boundary between cells, half a cell from either
// centre:
//   free cell:      d = D_occ − res/2    (≥ +res/2)
//   occupied cell:  d = −(D_free − res/2) (≤ −res/2)
// so bilinear interpolation between a free centre and its occupied neighbour crosses zero on
// their shared edge. Relative to the true distance to the occupied region (union of solid
// squares) the value is within res/2 for axis-aligned boundaries and within (√2 − 1/2)·res
// near corners, i.e. within one cell.
// Degenerate grids: with no occupied cell d = +L everywhere, with no free cell d = −L, where
// L = res·sqrt(W² + H²) is the grid diagonal, larger than any distance inside the grid. Both
// stay finite so the extension and every consumer keep working with ordinary arithmetic.
//
// Lookup (distance): with (u, v) = (p − origin)/res − ½ the continuous centre coordinates, the
// centre box is [0, W−1] × [0, H−1]. Inside it, d is the bilinear interpolant of the four
// surrounding centres and ∇d is the exact gradient of that same bilinear patch (the cell is
// chosen by floor, so on a shared edge the gradient of the upper/right cell's lower/left
// neighbour is used). Outside, with c the clamp of p to the box,
//   d(p) = d(c) − |p − c|,
//   ∇d(p) = P ∇d(c) − (p − c)/|p − c|,
// where P zeroes the components that were clamped (along them c does not move with p). This
// is the exact gradient of the extension, continuous in value across the border.

#include "riskplan/core/signed_distance_field.h"
#include "riskplan/core/format.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace riskplan {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// out[q] = min_p ((q − p)² + f[p]) over the p with finite f[p]; +∞ everywhere when there is
// none. v and z are scratch of sizes n and n + 1 (parabola apexes and envelope breakpoints).
void squaredDistanceTransform1d(const double* f, int n, double* out, int* v, double* z) {
  int k = -1;
  for (int q = 0; q < n; ++q) {
    if (!std::isfinite(f[q])) continue;
    if (k < 0) {
      k = 0;
      v[0] = q;
      z[0] = -kInfinity;
      z[1] = kInfinity;
      continue;
    }
    const double fq = f[q] + static_cast<double>(q) * q;
    double s = 0.0;
    while (true) {
      const int p = v[k];
      s = (fq - (f[p] + static_cast<double>(p) * p)) / (2.0 * (q - p));
      if (s > z[k]) break;
      --k;  // z[0] = −∞, so k never drops below 0
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = kInfinity;
  }
  if (k < 0) {
    std::fill(out, out + n, kInfinity);
    return;
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q) ++k;
    const double dq = q - v[k];
    out[q] = dq * dq + f[v[k]];
  }
}

// Squared distance, in cells², from every cell centre to the nearest centre with
// is_site(ix, iy); +∞ everywhere when there is no site.
template <typename IsSite>
std::vector<double> squaredEdt(int width, int height, IsSite is_site) {
  const int n_max = std::max(width, height);
  std::vector<double> f(n_max), out(n_max), z(n_max + 1);
  std::vector<int> v(n_max);
  std::vector<double> grid(static_cast<std::size_t>(width) * height);
  for (int iy = 0; iy < height; ++iy) {
    for (int ix = 0; ix < width; ++ix) f[ix] = is_site(ix, iy) ? 0.0 : kInfinity;
    squaredDistanceTransform1d(f.data(), width, &grid[static_cast<std::size_t>(iy) * width],
                               v.data(), z.data());
  }
  for (int ix = 0; ix < width; ++ix) {
    for (int iy = 0; iy < height; ++iy) f[iy] = grid[static_cast<std::size_t>(iy) * width + ix];
    squaredDistanceTransform1d(f.data(), height, out.data(), v.data(), z.data());
    for (int iy = 0; iy < height; ++iy) grid[static_cast<std::size_t>(iy) * width + ix] = out[iy];
  }
  return grid;
}

}  // namespace

SignedDistanceField::SignedDistanceField(Eigen::Vector2d origin, double resolution, int width,
                                         int height, std::vector<double> values_row_major)
    : origin_(std::move(origin)),
      resolution_(resolution),
      width_(width),
      height_(height),
      values_(std::move(values_row_major)) {
  if (!origin_.allFinite()) {
    throw std::invalid_argument("SignedDistanceField: origin must be finite");
  }
  if (!(resolution > 0.0) || !std::isfinite(resolution)) {
    throw std::invalid_argument("SignedDistanceField: resolution must be positive, got " +
                                formatNumber(resolution));
  }
  if (width <= 0 || height <= 0) {
    throw std::invalid_argument("SignedDistanceField: width and height must be positive, got " +
                                std::to_string(width) + " x " + std::to_string(height));
  }
  if (values_.size() != static_cast<std::size_t>(width) * height) {
    throw std::invalid_argument("SignedDistanceField: expected " +
                                std::to_string(static_cast<std::size_t>(width) * height) +
                                " values, got " + std::to_string(values_.size()));
  }
  for (std::size_t i = 0; i < values_.size(); ++i) {
    if (!std::isfinite(values_[i])) {
      throw std::invalid_argument("SignedDistanceField: value " + std::to_string(i) +
                                  " is not finite");
    }
  }
}

SignedDistanceField SignedDistanceField::fromOccupancy(const OccupancyGrid& grid) {
  const int w = grid.width();
  const int h = grid.height();
  if (w <= 0 || h <= 0) {
    throw std::invalid_argument("SignedDistanceField::fromOccupancy: empty occupancy grid");
  }
  const double res = grid.resolution();
  const std::vector<double> to_occupied =
      squaredEdt(w, h, [&grid](int ix, int iy) { return grid.occupied(ix, iy); });
  const std::vector<double> to_free =
      squaredEdt(w, h, [&grid](int ix, int iy) { return !grid.occupied(ix, iy); });
  const double diagonal = res * std::hypot(static_cast<double>(w), static_cast<double>(h));

  std::vector<double> values(static_cast<std::size_t>(w) * h);
  for (int iy = 0; iy < h; ++iy) {
    for (int ix = 0; ix < w; ++ix) {
      const std::size_t i = static_cast<std::size_t>(iy) * w + ix;
      if (grid.occupied(ix, iy)) {
        values[i] =
            std::isfinite(to_free[i]) ? -(res * std::sqrt(to_free[i]) - 0.5 * res) : -diagonal;
      } else {
        values[i] =
            std::isfinite(to_occupied[i]) ? res * std::sqrt(to_occupied[i]) - 0.5 * res : diagonal;
      }
    }
  }
  return SignedDistanceField(grid.origin(), res, w, h, std::move(values));
}

SignedDistanceField SignedDistanceField::withBoundaryWalls(const Eigen::Vector2d& min,
                                                           const Eigen::Vector2d& max) const {
  if (values_.empty()) {
    throw std::invalid_argument("SignedDistanceField::withBoundaryWalls: empty field");
  }
  if (!min.allFinite() || !max.allFinite() || !(max.array() > min.array()).all()) {
    throw std::invalid_argument("SignedDistanceField::withBoundaryWalls: box max must exceed min");
  }
  std::vector<double> values = values_;
  for (int iy = 0; iy < height_; ++iy) {
    for (int ix = 0; ix < width_; ++ix) {
      const Eigen::Vector2d c = origin_ + resolution_ * Eigen::Vector2d(ix + 0.5, iy + 0.5);
      // Inside: distance to the nearest side. Outside: minus the distance to the box.
      const Eigen::Vector2d below = min - c;  // > 0 along an axis where c is under min
      const Eigen::Vector2d above = c - max;  // > 0 where c is over max
      const Eigen::Vector2d outside = below.cwiseMax(above).cwiseMax(0.0);
      const double wall = outside.squaredNorm() > 0.0
                              ? -outside.norm()
                              : std::min((c - min).minCoeff(), (max - c).minCoeff());
      double& v = values[static_cast<std::size_t>(iy) * width_ + ix];
      v = std::min(v, wall);
    }
  }
  return SignedDistanceField(origin_, resolution_, width_, height_, std::move(values));
}

double SignedDistanceField::distance(const Eigen::Vector2d& p, Eigen::Vector2d* gradient) const {
  if (values_.empty()) {
    throw std::logic_error("SignedDistanceField::distance called on an empty field");
  }
  // Continuous centre coordinates and their clamp to the centre box [0, W−1] × [0, H−1].
  const double u = (p.x() - origin_.x()) / resolution_ - 0.5;
  const double v = (p.y() - origin_.y()) / resolution_ - 0.5;
  const double u_max = width_ - 1;
  const double v_max = height_ - 1;
  const bool clamped_u = !(u >= 0.0 && u <= u_max);  // also true for NaN
  const bool clamped_v = !(v >= 0.0 && v <= v_max);
  const double uc = clamped_u ? (u > u_max ? u_max : 0.0) : u;
  const double vc = clamped_v ? (v > v_max ? v_max : 0.0) : v;

  // Bilinear patch with corners (i0, j0) … (i1, j1); a one-cell-wide axis collapses to i1 = i0.
  const int i0 = std::min(static_cast<int>(uc), std::max(width_ - 2, 0));
  const int j0 = std::min(static_cast<int>(vc), std::max(height_ - 2, 0));
  const int i1 = std::min(i0 + 1, width_ - 1);
  const int j1 = std::min(j0 + 1, height_ - 1);
  const double fx = i1 > i0 ? uc - i0 : 0.0;
  const double fy = j1 > j0 ? vc - j0 : 0.0;
  const double d00 = cellValue(i0, j0);
  const double d10 = cellValue(i1, j0);
  const double d01 = cellValue(i0, j1);
  const double d11 = cellValue(i1, j1);
  const double d_bottom = d00 + fx * (d10 - d00);
  const double d_top = d01 + fx * (d11 - d01);
  double value = d_bottom + fy * (d_top - d_bottom);

  Eigen::Vector2d grad(((1.0 - fy) * (d10 - d00) + fy * (d11 - d01)) / resolution_,
                       (d_top - d_bottom) / resolution_);

  if (clamped_u || clamped_v) {
    const Eigen::Vector2d c(clamped_u ? origin_.x() + (uc + 0.5) * resolution_ : p.x(),
                            clamped_v ? origin_.y() + (vc + 0.5) * resolution_ : p.y());
    const Eigen::Vector2d delta = p - c;  // non-zero only along clamped axes
    const double dist = delta.norm();
    if (dist > 0.0) {
      value -= dist;
      if (clamped_u) grad.x() = 0.0;
      if (clamped_v) grad.y() = 0.0;
      grad -= delta / dist;
    }
  }
  if (gradient != nullptr) *gradient = grad;
  return value;
}

}  // namespace riskplan
