#pragma once
// Boolean occupancy grid and the ways to make one: rasterised primitives, or a ROS
// map_server map (YAML + PGM/PNG image).

#include <Eigen/Core>
#include <string>
#include <vector>

namespace riskplan {

// Cell (ix, iy) covers [origin + ix·res, origin + (ix+1)·res) × (same in y); iy grows with y
// (the map_server image's first row is the top, i.e. the largest iy). origin in m, resolution
// in m per cell. occupied/setOccupied do not range-check (hot path): 0 ≤ ix < width,
// 0 ≤ iy < height is the caller's.
class OccupancyGrid {
 public:
  OccupancyGrid() = default;
  // All cells free. Throws std::invalid_argument for a non-finite origin, a resolution that is
  // not positive and finite, or a non-positive width or height.
  OccupancyGrid(Eigen::Vector2d origin, double resolution, int width, int height);

  bool occupied(int ix, int iy) const { return cells_[iy * width_ + ix] != 0; }
  void setOccupied(int ix, int iy, bool value) { cells_[iy * width_ + ix] = value ? 1 : 0; }
  Eigen::Vector2d cellCentre(int ix, int iy) const;

  const Eigen::Vector2d& origin() const { return origin_; }
  double resolution() const { return resolution_; }
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  Eigen::Vector2d origin_ = Eigen::Vector2d::Zero();
  double resolution_ = 1.0;
  int width_ = 0;
  int height_ = 0;
  std::vector<unsigned char> cells_;
};

// Primitive obstacles, in world coordinates (m, rad).
struct CircleObstacle {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double radius = 1.0;
};
struct RectangleObstacle {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  Eigen::Vector2d size = Eigen::Vector2d::Ones();  // full side lengths before rotation
  double yaw_rad = 0.0;
};
struct PolygonObstacle {
  std::vector<Eigen::Vector2d> vertices;  // simple polygon, either orientation
};
struct ObstacleSet {
  std::vector<CircleObstacle> circles;
  std::vector<RectangleObstacle> rectangles;
  std::vector<PolygonObstacle> polygons;

  bool contains(const Eigen::Vector2d& p) const;  // exact point-in-obstacle test
};

// A cell is occupied when its centre lies inside any primitive.
OccupancyGrid rasterize(const ObstacleSet& obstacles, const Eigen::Vector2d& origin,
                        double resolution, int width, int height);

}  // namespace riskplan
