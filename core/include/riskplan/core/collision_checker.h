#pragma once
// Independent dense collision check: judges a path against the occupancy grid itself (each
// occupied cell a solid square), not against the SDF the planners optimise, so a planner
// cannot pass its own exam by an interpolation artefact.

#include <Eigen/Core>
#include <vector>

#include "riskplan/core/robot_model.h"
#include "riskplan/core/world.h"

namespace riskplan {

struct CollisionReport {
  bool collision_free = true;  // every sphere clear of every occupied cell, inside bounds
  bool inside_bounds = true;   // every sphere disc inside the world bounds
  // min over configurations and spheres of (distance from centre to nearest occupied
  // square − radius), m; capped at kMaxReportedClearance when nothing is that close.
  double min_clearance = 0.0;
  // First configuration that is not collision-free (a sphere touching or overlapping an
  // occupied square, or leaving the bounds), −1 if none; the point is that sphere's centre.
  int first_collision_index = -1;  // index into the configurations, −1 if none
  Eigen::Vector2d first_collision_point = Eigen::Vector2d::Zero();
};

constexpr double kMaxReportedClearance = 5.0;  // m

// The checker with its per-world index (for each grid row, the nearest occupied cell left and
// right of every cell, O(cells) to build) kept for repeated checks against one world.
// checkCollisions builds one per call. Holds copies, so the World may go away afterwards.
// Space outside the occupancy grid but inside the bounds counts as free. The const methods only
// read the index, so concurrent checks from several threads are safe.
class CollisionChecker {
 public:
  explicit CollisionChecker(const World& world);

  CollisionReport check(const RobotModel& robot,
                        const std::vector<Eigen::VectorXd>& configurations) const;

  // Exact Euclidean distance from p to the nearest occupied cell (a solid closed square),
  // or max_distance_m when no occupied cell is closer than that; 0 inside an occupied cell.
  double distanceToOccupied(const Eigen::Vector2d& p, double max_distance_m) const;

 private:
  WorldBounds bounds_;
  Eigen::Vector2d origin_ = Eigen::Vector2d::Zero();
  double resolution_ = 1.0;
  int width_ = 0;
  int height_ = 0;
  std::vector<int> next_occupied_right_;  // [iy·W + ix]: smallest occupied i ≥ ix, or W
  std::vector<int> next_occupied_left_;   // [iy·W + ix]: largest occupied i ≤ ix, or −1
};

// configurations: each of length robot.configurationDim(). Checks exactly the given
// configurations; use densifyPolyline (or GP interpolation) to make them dense.
CollisionReport checkCollisions(const World& world, const RobotModel& robot,
                                const std::vector<Eigen::VectorXd>& configurations);

// Linear resampling of a polyline of configurations so that consecutive positions are at
// most max_step_m apart (yaw interpolated linearly, as in the trajectory representation).
std::vector<Eigen::VectorXd> densifyPolyline(const std::vector<Eigen::VectorXd>& configurations,
                                             double max_step_m);

}  // namespace riskplan
