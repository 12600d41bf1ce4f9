#pragma once
// Signed distance field on a regular grid (docs/math.md#sdf).

#include <Eigen/Core>
#include <vector>

#include "riskplan/core/occupancy_grid.h"

namespace riskplan {

// Values at cell centres: centre of cell (ix, iy) is origin + ((ix + ½)·res, (iy + ½)·res).
// d > 0 outside obstacles, d < 0 inside, built by two exact Euclidean distance transforms.
//
// Outside the grid the field is extended continuously as d(p) = d(c) − |p − c| with c the
// closest point of the grid's centre box: it keeps falling with distance from the map, so
// leaving the map is eventually penalised like entering an obstacle, and no lookup ever
// reads out of bounds.
class SignedDistanceField {
 public:
  SignedDistanceField() = default;
  // values in m. Throws std::invalid_argument for a non-finite origin, a non-positive
  // resolution or size, a value count other than width·height, or a non-finite value.
  SignedDistanceField(Eigen::Vector2d origin, double resolution, int width, int height,
                      std::vector<double> values_row_major);  // values[iy * width + ix]

  // Throws std::invalid_argument for an empty grid.
  static SignedDistanceField fromOccupancy(const OccupancyGrid& grid);

  // The same field with the outside of the box [min, max] as one more obstacle: every cell
  // value becomes min(d, b) with b the signed distance of the cell centre to the box's
  // boundary (positive inside, negative outside). Distance to a union of obstacles is the
  // minimum of the distances, so the result is the SDF of obstacles ∪ outside-of-box, and a
  // planner that keeps d ≥ ρ keeps its body inside the box. Throws std::invalid_argument for
  // a box with max ≤ min or non-finite corners, or on an empty field.
  SignedDistanceField withBoundaryWalls(const Eigen::Vector2d& min, const Eigen::Vector2d& max) const;

  // Bilinear value at p (m); if gradient is non-null it receives the gradient of the same
  // bilinear patch (consistent with the value, as the Jacobian checks require). Throws
  // std::logic_error on a default-constructed (empty) field. Const and thread-safe.
  double distance(const Eigen::Vector2d& p, Eigen::Vector2d* gradient = nullptr) const;

  const Eigen::Vector2d& origin() const { return origin_; }
  double resolution() const { return resolution_; }
  int width() const { return width_; }
  int height() const { return height_; }
  double cellValue(int ix, int iy) const { return values_[iy * width_ + ix]; }

 private:
  Eigen::Vector2d origin_ = Eigen::Vector2d::Zero();
  double resolution_ = 1.0;
  int width_ = 0;
  int height_ = 0;
  std::vector<double> values_;
};

}  // namespace riskplan
